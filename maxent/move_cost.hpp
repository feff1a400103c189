#pragma once
// The base cost of a move: why every MaxEnt model on a real network charges one.
//
// Z is finite only while the spectral radius of M = exp(-move costs) is below 1. Real networks
// are drawn with sub-metre edges (junction clusters, stubs of 0.2 m, two-way streets with
// U-turns at their ends), so with weights on time, length, classes and turns alone some cycles
// cost almost nothing, and a profile such as {"travel_time": 0.1, "turn_left": 1.0} or a
// learned model with a small time weight has no finite Z at all: the route distribution
// would put its mass on circling a junction. Learning then drives the weights to the edge of
// the convergent region, where the likelihood is ill-conditioned and training never ends.
//
// The answer here is a fixed cost kappa on every move (every edge entered), chosen per network
// as the smallest that makes every weight vector theta >= 0 convergent: with A the 0/1
// transition matrix of the network, M(theta) <= exp(-kappa) A entrywise, so
//   rho(M) <= exp(-kappa) rho(A) <= exp(-margin)   for kappa = ln rho(A) + margin.
// rho(A) is bounded from above by Collatz-Wielandt (rho(A) <= max_k (A x)_k / x_k for any
// x > 0) with x from a few hundred power iterations, so the guarantee does not depend on how
// well they converged. It is the "link constant" of recursive logit route choice models
// (Fosgerau, Frejinger and Karlstrom 2013) held fixed: a driver's dislike of every extra
// junction passed, and the same thing as a discount of exp(-kappa) per move in an MDP.
// Measured effects are in docs/model.md.
#include <string>
#include <vector>

#include "graph/features.hpp"
#include "graph/road_graph.hpp"

namespace routepref::maxent {

// ln of an upper bound of the spectral radius of the network's transition matrix, plus a
// margin of 0.1 (so rho(M) <= 0.905 for every theta >= 0). 0 for a network without cycles.
double convergent_move_cost(const graph::RoadGraph& graph);

// The features of a MaxEnt model: graph::compute_features with the move cost set.
graph::FeatureMatrices model_features(const graph::RoadGraph& graph,
                                      const std::vector<std::string>& names, double move_cost);

}  // namespace routepref::maxent
