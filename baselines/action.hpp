#pragma once
// The action-based model (Ramachandran & Amir 2007; Neu & Szepesvari 2007; Ziebart et al.
// 2008's "action" baseline): at each edge e of a trip to destination d the driver takes the
// next edge a with the Boltzmann probability of its Q value,
//   P(a | e, d) = exp(-Q(e, a)) / sum_b exp(-Q(e, b)),  Q(e, a) = c(e -> a) + V_d(a),
// where c is the cost of the move under theta (the move cost included, as in MaxEnt) and V_d
// the least cost from a to d. The destination replaces the MDP's single goal: V is one
// backward search per destination. theta maximises the likelihood of the train trips' moves
// (L-BFGS-B on theta >= 0, counts scaled as in maxent/trainer.hpp); V is piecewise linear in
// theta, and its gradient is the feature counts of the least-cost route from a (a subgradient
// where two routes tie). Moves from which d cannot be reached have probability 0.
//
// The contrast with MaxEnt, as Ziebart et al. put it: probability is decided locally at each
// edge, so a route's probability depends on how many alternatives each junction offers, not
// on the cost of whole routes.
#include <Eigen/Core>
#include <iosfwd>
#include <vector>

#include "graph/features.hpp"
#include "graph/road_graph.hpp"
#include "maxent/likelihood.hpp"

namespace routepref::baselines {

// -log P of the trips' moves at theta (summed), and its gradient if asked.
double action_nll(const graph::RoadGraph& graph, const graph::FeatureMatrices& features,
                  const Eigen::VectorXd& theta, const std::vector<maxent::Trip>& trips,
                  Eigen::VectorXd* gradient, int threads);
// P(a | e, d) for the transitions out of e (in the graph's order; 0 where d is unreachable).
std::vector<double> action_policy(const graph::RoadGraph& graph,
                                  const graph::FeatureMatrices& features,
                                  const Eigen::VectorXd& theta, graph::EdgeIndex e,
                                  graph::EdgeIndex d);

struct ActionOptions {
    int max_iterations = 100;
    int threads = 0;
    std::ostream* progress = nullptr;
};
struct ActionResult {
    Eigen::VectorXd theta;
    double nll_per_trip = 0;
    int iterations = 0, evaluations = 0;
    std::string status;
};
ActionResult fit_action_model(const graph::RoadGraph& graph, const graph::FeatureMatrices& features,
                              const std::vector<maxent::Trip>& trips, const ActionOptions& options);

}  // namespace routepref::baselines
