#pragma once
// The planner the margin and game learners call once per iteration: the least-cost route of
// every trip under a cost, and the feature expectations of those routes. It is the "optimal
// policy for reward w" of Abbeel & Ng, MWAL and MMP on a road network, where a policy is only
// ever asked the way from each trip's origin to that trip's destination.
#include <Eigen/Core>
#include <functional>
#include <vector>

#include "graph/edge_search.hpp"
#include "graph/features.hpp"
#include "graph/road_graph.hpp"
#include "maxent/likelihood.hpp"

namespace routepref::baselines {

// Trips grouped by destination, in destination order: (destination, the trips' positions).
std::vector<std::pair<std::uint32_t, std::vector<std::size_t>>> group_by_destination(
    const std::vector<maxent::Trip>& trips);
// The edges one move on from every edge of the given trips but their last: where the trips'
// next-edge choices lead (with repeats).
std::vector<std::uint32_t> choice_targets(const graph::RoadGraph& graph,
                                          const std::vector<maxent::Trip>& trips,
                                          const std::vector<std::size_t>& members);

// The least-cost route of each trip from its origin to its destination (costs >= 0; ties go to
// the first route found, the same for any thread count): one backward search per destination,
// stopped once its trips' origins are settled. A trip whose destination cannot be reached from
// its origin gets an empty route.
std::vector<std::vector<graph::EdgeIndex>> least_cost_routes(const graph::RoadGraph& graph,
                                                             const Eigen::VectorXd& edge_cost,
                                                             const Eigen::VectorXd& transition_cost,
                                                             const std::vector<maxent::Trip>& trips,
                                                             int threads);

// Least costs V_d(e) to one destination d from the edges a backward search settles, and, if
// asked, the feature counts of the least-cost routes they come from (the value features of
// the action model and OptV). Kept between solves, so that many destinations reuse the arrays.
class DestinationValues {
  public:
    explicit DestinationValues(const graph::RoadGraph& graph);
    // Searches backward from d until every edge of `needed` is settled (empty: all it reaches).
    void solve(const graph::FeatureMatrices& features, const Eigen::VectorXd& edge_cost,
               const Eigen::VectorXd& transition_cost, graph::EdgeIndex d,
               std::vector<std::uint32_t> needed, bool with_counts);
    bool settled(std::uint32_t e) const { return m_position[e] != kNone; }
    double value(std::uint32_t e) const { return m_search.distance(graph::EdgeIndex(e)); }
    // Of a settled edge, when solved with counts.
    const Eigen::VectorXd& counts(std::uint32_t e) const { return m_counts[m_position[e]]; }

  private:
    static constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
    const graph::RoadGraph& m_graph;
    graph::EdgeSearch m_search;
    std::vector<std::uint32_t> m_settled;   // in order
    std::vector<Eigen::VectorXd> m_counts;  // per settled edge, same order
    std::vector<std::uint32_t> m_position;  // of a settled edge in m_settled
};

// Feature counts of routes (maxent::path_features), averaged over them: the feature
// expectations of a policy on these trips. Empty routes count as the trip's own route.
Eigen::VectorXd mean_features(const graph::RoadGraph& graph, const graph::FeatureMatrices& features,
                              const std::vector<std::vector<graph::EdgeIndex>>& routes,
                              const std::vector<maxent::Trip>& trips);
// The demonstrations' own feature expectations.
Eigen::VectorXd expert_features(const graph::RoadGraph& graph,
                                const graph::FeatureMatrices& features,
                                const std::vector<maxent::Trip>& trips);

// Per feature, the scale that puts the features on a par: the demonstrations' mean count per
// trip (1 where it is 0). The margin and game learners work on counts divided by it, as the
// MaxEnt trainer does (maxent/trainer.hpp).
Eigen::VectorXd feature_scale(const Eigen::VectorXd& expert);

}  // namespace routepref::baselines
