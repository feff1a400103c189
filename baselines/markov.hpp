#pragma once
// Behavioural cloning: the Markov model of next edges. P(next edge | edge) is counted from the
// train trips, with add-alpha (Laplace) smoothing over the ways on and stopping:
//   P(a | e)    = (n(e -> a) + alpha) / (n(e) + alpha * (out(e) + 1))
//   P(stop | e) = (n_end(e)  + alpha) / (n(e) + alpha * (out(e) + 1))
// where n(e) counts the trips that passed through or ended on e. Stopping is the one choice
// road networks add to a policy: it keeps every row below 1, so the chain's path sums are
// finite and P(route | o, d), the chain conditioned on reaching d, is a distribution. The
// most probable route is the least-cost one under -log P(a | e).
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <vector>

#include "graph/road_graph.hpp"
#include "maxent/likelihood.hpp"

namespace routepref::baselines {

struct MarkovCounts {
    double alpha = 1;
    std::vector<double> moves;  // per transition
    std::vector<double> ends;   // per edge: trips that ended on it
};
MarkovCounts count_moves(const graph::RoadGraph& graph, const std::vector<maxent::Trip>& trips,
                         double alpha = 1);
// P(a | e) per transition, and P(stop | e) per edge.
Eigen::VectorXd move_probabilities(const graph::RoadGraph& graph, const MarkovCounts& counts);
Eigen::VectorXd stop_probabilities(const graph::RoadGraph& graph, const MarkovCounts& counts);

// Stored by edge id: {"alpha", "moves": [[from, to, n], ...], "ends": [[edge, n], ...]}.
nlohmann::json to_json(const graph::RoadGraph& graph, const MarkovCounts& counts);
// Throws std::invalid_argument on an edge or a move the graph does not have.
MarkovCounts markov_from_json(const graph::RoadGraph& graph, const nlohmann::json& j);

}  // namespace routepref::baselines
