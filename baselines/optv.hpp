#pragma once
// Inverse optimal control in linearly solvable MDPs, OptV (Dvijotham & Todorov 2010): the
// value function's weights learned directly from the observed moves, with no planning inside
// the optimisation. In an LMDP with passive dynamics p (here: every way on alike), the optimal
// controlled moves are
//   u(a | e) = p(a | e) exp(-v(a)) / sum_b p(b | e) exp(-v(b)),
// and the likelihood of observed moves is log-concave in v, so a v linear in weights w is
// learned by convex maximum likelihood (L-BFGS, w of any sign).
//
// On a road network the value depends on where the trip is going, so v is per destination:
// v_d(a) = w . phi_d(a), where phi_d(a) are the feature counts (scaled as in
// apprenticeship.hpp) of the fastest route from a to d, from one backward search per
// destination. The desirability exp(-v_d) of the paper's first-exit problem is then 1 at d.
// The most likely route is the least-cost one under -log u(a | e, d): each question searches
// backward from its destination once. The state cost the paper recovers from v,
// q = v + log sum p exp(-v), is per destination here too, so OptV's model has no cost per move:
// `route` and `eval` answer with optv_route, `destination` and `serve` refuse it.
#include <Eigen/Core>
#include <functional>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "graph/features.hpp"
#include "graph/road_graph.hpp"
#include "graph/shortest_path.hpp"
#include "maxent/likelihood.hpp"

namespace routepref::baselines {

struct OptvModel {
    Eigen::VectorXd weights;  // w, on phi scaled by `scale`
    Eigen::VectorXd scale;
};

// -log u of the trips' moves (summed) under the model, and its gradient in w if asked.
double optv_nll(const graph::RoadGraph& graph, const graph::FeatureMatrices& features,
                const OptvModel& model, const std::vector<maxent::Trip>& trips,
                Eigen::VectorXd* gradient, int threads);
// u(a | e, d) for the transitions out of e, in the graph's order.
std::vector<double> optv_policy(const graph::RoadGraph& graph,
                                const graph::FeatureMatrices& features, const OptvModel& model,
                                graph::EdgeIndex e, graph::EdgeIndex d);
// The most likely route from `from` to `to` under u; none if `to` cannot be reached.
std::optional<graph::Path> optv_route(const graph::RoadGraph& graph,
                                      const graph::FeatureMatrices& features,
                                      const OptvModel& model, graph::EdgeIndex from,
                                      graph::EdgeIndex to);

struct OptvOptions {
    int max_iterations = 100;
    int threads = 0;
    std::ostream* progress = nullptr;
};
struct OptvResult {
    OptvModel model;
    double nll_per_trip = 0;
    int iterations = 0;
    std::string status;
};
OptvResult optv(const graph::RoadGraph& graph, const graph::FeatureMatrices& features,
                const std::vector<maxent::Trip>& trips, const OptvOptions& options);

}  // namespace routepref::baselines
