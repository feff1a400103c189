#pragma once
// Multiplicative weights for apprenticeship learning (Syed & Schapire 2007, MWAL). A two-player
// game: the learner picks a (mixed) policy, nature picks cost weights w from the simplex, and
// the learner's payoff is how much cheaper its routes are than the expert's under w,
//   v(psi, w) = w . (mu_E - mu(psi))          (counts scaled as in apprenticeship.hpp).
// Nature plays multiplicative weights, the learner best-responds with the least-cost policy
// under nature's current w; after T rounds the uniform mixture of the T policies has game value
// v = min_w v(mixture, w) = min_i (mu_E - mubar)_i >= v* - O(sqrt(log k / T)), and v* >= 0
// (the expert's own routes are a policy): the mixture is at least as good as the expert for
// every w in the simplex, up to that term. The model's weights are those of the single policy
// of the mixture with the highest value of its own; the mixture's weights are kept.
#include <Eigen/Core>
#include <iosfwd>
#include <vector>

#include "graph/features.hpp"
#include "graph/road_graph.hpp"
#include "maxent/likelihood.hpp"

namespace routepref::baselines {

struct MwalOptions {
    int rounds = 50;
    int threads = 0;
    std::ostream* progress = nullptr;
};
struct MwalResult {
    Eigen::VectorXd theta;                      // the best single policy's weights
    std::vector<Eigen::VectorXd> policies;      // the mixture: weights per round (unscaled)
    std::vector<Eigen::VectorXd> expectations;  // their mu (scaled)
    Eigen::VectorXd expert;                     // mu_E (scaled)
    double game_value = 0;                      // of the uniform mixture
};
MwalResult mwal(const graph::RoadGraph& graph, const graph::FeatureMatrices& features,
                const std::vector<maxent::Trip>& trips, const MwalOptions& options);

}  // namespace routepref::baselines
