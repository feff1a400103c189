#pragma once
// Apprenticeship learning via inverse RL (Abbeel & Ng 2004), both of its algorithms.
//
// A policy's feature expectations mu are the mean feature counts of its routes on the train
// trips (each trip's origin to its destination: what replaces the start-state distribution and
// the discount); the expert's are the demonstrations' own. Counts are divided by the
// expert's (feature_scale), so every feature is 1 for the expert. Each iteration finds the
// weights w that separate the expert from the policies found so far, and the next policy is
// the least-cost one under w (least_cost_routes):
//   projection  w = mubar - mu_E, where mubar is mu_E's projection onto the segment from the
//               last mubar to the new policy's mu (the mixture of the policies so far);
//               its distance |mu_E - mubar| falls every iteration
//   maxmargin   w maximises the margin t = min_j w.(mu_j - mu_E) over |w| <= 1: a quadratic
//               programme (min |w|^2 s.t. w.(mu_j - mu_E) >= 1, w >= 0, solved in its dual with
//               L-BFGS-B); t is the distance it reports
// Costs must be >= 0 for the planner, so w is kept >= 0: projection plans with w's positive
// part, max-margin constrains it. Both stop when the distance falls below epsilon (relative to
// |mu_E|, about sqrt(features)), when it no longer falls (the expert lies beyond what policies
// of weights >= 0 reach), or after max_iterations. The model's weights are those of the
// policy whose mu is nearest to mu_E; all policies and the mixture's coefficients are kept.
#include <Eigen/Core>
#include <iosfwd>
#include <vector>

#include "graph/features.hpp"
#include "graph/road_graph.hpp"
#include "maxent/likelihood.hpp"

namespace routepref::baselines {

struct ApprenticeshipOptions {
    bool max_margin = false;
    int max_iterations = 30;
    double epsilon = 0.01;
    int threads = 0;
    std::ostream* progress = nullptr;
};
struct ApprenticeshipResult {
    Eigen::VectorXd theta;                      // the chosen policy's weights (per feature)
    std::vector<Eigen::VectorXd> policies;      // each policy's weights, the first the start
    std::vector<Eigen::VectorXd> expectations;  // each policy's mu (scaled)
    Eigen::VectorXd expert;                     // mu_E (scaled: 1, or 0 where it is 0)
    std::vector<double> mixture;                // projection: the coefficients of mubar
    std::vector<double> distance;               // per iteration: |mu_E - mubar|, or the margin t
    bool reached_epsilon = false;
};
ApprenticeshipResult apprenticeship(const graph::RoadGraph& graph,
                                    const graph::FeatureMatrices& features,
                                    const std::vector<maxent::Trip>& trips,
                                    const ApprenticeshipOptions& options);

// max t s.t. w.a_j >= t for every row a_j of A, |w| <= 1, w >= 0: the max-margin step. Returns
// (w, t); t = 0 and w = 0 where no w >= 0 gives every row a positive margin.
std::pair<Eigen::VectorXd, double> max_margin(const Eigen::MatrixXd& a);

}  // namespace routepref::baselines
