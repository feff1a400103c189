#pragma once
// Route questions under a learned model: the most likely route, k genuinely different
// alternatives, the probability of a given route and next-edge probabilities.
//
// Alternatives are drawn from the model's own route distribution (exact sampling with the
// destination's policy) and deduplicated, then ranked by probability; the most likely route
// always comes first. Sampling was chosen over k-shortest paths with a diversity rule because
// it needs no overlap threshold: routes that differ by a one-edge detour are rare exactly
// when the model says such detours are unlikely, and every route it returns carries a
// meaningful probability.
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "graph/features.hpp"
#include "graph/landmarks.hpp"
#include "graph/road_graph.hpp"
#include "graph/shortest_path.hpp"
#include "maxent/likelihood.hpp"
#include "maxent/path_sums.hpp"

namespace routepref::predict {

struct ScoredRoute {
    std::vector<graph::EdgeIndex> edges;
    double cost = 0;
    double probability = 0;  // P(route | origin, destination) under the model
};

class RouteModel {
  public:
    // theta is ordered as features.names. Throws std::invalid_argument on negative costs.
    RouteModel(const graph::RoadGraph& graph, const graph::FeatureMatrices& features,
               const Eigen::VectorXd& theta);
    // A model given by its costs per edge entered and per transition taken (a learner whose
    // costs are not weights per feature, baselines/learner.hpp). Throws on negative costs.
    RouteModel(const graph::RoadGraph& graph, graph::RouteCosts costs);

    const graph::RoadGraph& graph() const { return m_graph; }
    const Eigen::VectorXd& edge_cost() const { return m_edge_cost; }
    const Eigen::VectorXd& transition_cost() const { return m_transition_cost; }

    // Minimum learned cost (A* with landmark bounds; the landmarks are found on first use).
    std::optional<graph::Path> most_likely(graph::EdgeIndex from, graph::EdgeIndex to) const;
    // log Z(from, to); -inf when `to` cannot be reached. Throws if the model diverges.
    double log_partition(graph::EdgeIndex from, graph::EdgeIndex to) const;
    // Cost of a path (every move charged); throws if a move is not a transition.
    double cost(const std::vector<graph::EdgeIndex>& edges) const;
    // P(route | its first edge, its last edge).
    double probability(const std::vector<graph::EdgeIndex>& edges) const;
    // The most likely route and up to k - 1 distinct others, most probable first.
    std::vector<ScoredRoute> alternatives(graph::EdgeIndex from, graph::EdgeIndex to, int k,
                                          std::uint64_t seed = 1) const;
    // P(next edge | at edge `at`, heading for `to`), over the transitions out of `at`.
    std::vector<std::pair<graph::EdgeIndex, double>> next_edge_probabilities(
        graph::EdgeIndex at, graph::EdgeIndex to) const;
    // At each edge of `route` but the last, the most probable next edge heading for the
    // route's last edge (the first of equal ones; invalid where none leads there): one solve
    // for the whole route, where next_edge_probabilities solves once per call.
    std::vector<graph::EdgeIndex> most_probable_next_edges(
        const std::vector<graph::EdgeIndex>& route) const;
    // The factorisation of I - M under the model's costs, made on first use (one sparse LU;
    // the shortest-path questions never need it). Throws if the model's Z diverges.
    const maxent::PathSums& path_sums() const;

    // The A* landmarks under the model's costs, found on first use (2 x 16 searches over the
    // graph); a server makes them before its first request.
    const graph::Landmarks& landmarks() const;

  private:
    // Path sums G(., to) in column 0 of a block.
    maxent::LongBlock towards(graph::EdgeIndex to) const;

    const graph::RoadGraph& m_graph;
    Eigen::VectorXd m_edge_cost, m_transition_cost;
    mutable std::once_flag m_landmarks_once;
    mutable std::unique_ptr<graph::Landmarks> m_landmarks;
    mutable std::once_flag m_sums_once;
    mutable std::unique_ptr<maxent::PathSums> m_sums;
};

// A model whose cost is one feature of weight 1: "travel_time" routes fastest, "length"
// shortest. The baselines of `route --cost`, evaluation, validation and the server.
RouteModel one_feature_model(const graph::RoadGraph& graph, const std::string& feature);

}  // namespace routepref::predict
