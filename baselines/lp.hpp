#pragma once
// Linear-programming IRL (Ng & Russell 2000), both of its forms, solved with GLPK's simplex.
//
// Finite MDP with a known policy (their section 3): the reward vector R that makes the policy
// a1 optimal with the largest margin, sparsest,
//   max  sum_s min_{a != a1(s)} (P_a1(s) - P_a(s)) (I - gamma P_a1)^-1 R  -  l1 |R|_1
//   s.t. (P_a1 - P_a) (I - gamma P_a1)^-1 R >= 0 for every a,   |R_s| <= r_max.
// It needs the MDP's transition matrices, which a trip log does not have: it is here for its
// paper's test (the 5 x 5 grid world, whose recovered reward peaks at the goal).
//
// Sampled trajectories with linear function approximation (their section 5): the form that
// runs on a road network. Reward = -cost, cost = alpha . features (scaled as in
// apprenticeship.hpp), and V(pi) = -alpha . mu(pi) over the train trips. Each iteration adds
// the least-cost policy under the current alpha, then solves
//   max  sum_i p(alpha . (mu_i - mu_E))   over 0 <= alpha_j <= 1,   p(x) = min(x, 2 x)
// (an LP with one variable z_i <= x_i, z_i <= 2 x_i per policy). The bounds are the paper's
// |alpha_j| <= 1 with the sign that keeps costs >= 0. It stops when alpha no longer changes,
// when the LP's answer is alpha = 0 (keeping the last), or after max_iterations.
#include <Eigen/Core>
#include <iosfwd>
#include <vector>

#include "graph/features.hpp"
#include "graph/road_graph.hpp"
#include "maxent/likelihood.hpp"

namespace routepref::baselines {

// transitions[a](s, s') = P(s' | s, a); policy[s] = a1(s). Throws std::runtime_error if GLPK
// finds no optimum.
Eigen::VectorXd lp_reward(const std::vector<Eigen::MatrixXd>& transitions,
                          const std::vector<int>& policy, double gamma, double l1, double r_max);

struct LpOptions {
    int max_iterations = 30;
    int threads = 0;
    std::ostream* progress = nullptr;
};
struct LpResult {
    Eigen::VectorXd theta;                  // per feature (alpha / scale)
    std::vector<double> objective;          // the LP's optimum per iteration
    std::vector<Eigen::VectorXd> policies;  // each policy's weights
};
LpResult lp_irl(const graph::RoadGraph& graph, const graph::FeatureMatrices& features,
                const std::vector<maxent::Trip>& trips, const LpOptions& options);

}  // namespace routepref::baselines
