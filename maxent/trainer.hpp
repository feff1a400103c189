#pragma once
// Training: minimise (NLL(theta) + l2 * |theta|^2) / trips over theta >= 0 with L-BFGS-B
// (LBFGSpp). Non-negative weights on non-negative features keep every cost >= 0.
//
// Staying convergent. Z is finite only inside R = {theta : spectral radius of M(theta) < 1}.
// The entries of M are exp(-linear in theta), so the spectral radius is log-convex in theta
// (Kingman 1961) and R is convex. The start is scaled up until it lies in R, and the line
// search (GuardedLineSearch in trainer.cpp) halves a trial step until it lands in R and then
// never looks beyond it: by convexity every point the More-Thuente search then tries lies in
// R as well. A diverged evaluation is therefore never mistaken for a number.
//
// Optimisation runs on u = theta * s, where s is each feature's mean count per trip, so that
// every coordinate moves a trip's cost by about the same amount (one step size fits all).
#include <Eigen/Core>
#include <cmath>
#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

#include "maxent/likelihood.hpp"

namespace routepref::maxent {

enum class TrainStatus { converged, iteration_limit, line_search_failed, numerical_problem };
std::string to_string(TrainStatus s);

struct IterationRecord {
    double loss = 0;              // per trip, with the L2 term
    double gradient_norm = 0;     // projected, in u (the convergence measure)
    double validation_nll = NAN;  // from TrainOptions::validation
};

struct TrainOptions {
    double l2 = 0;  // lambda, in theta units, on the summed NLL
    int max_iterations = 200;
    double epsilon = 1e-6;  // projected gradient norm (of the per-trip loss, in u) at convergence
    // or: the loss fell by less than this, relative, in one iteration (L-BFGS-B's usual
    // "factr" test; scipy's default is 2.2e-9). Near the optimum of a flat valley the
    // gradient test alone spends its last dozen iterations on digits nobody reads.
    double relative_decrease = 1e-10;
    // select_l2's tolerance for ranking the λs of a grid (the chosen one is then fitted on
    // with relative_decrease).
    double ranking_decrease = 1e-7;
    int threads = 0;
    std::ostream* progress = nullptr;  // iteration, loss, gradient norm, seconds
    // Where to start (theta, e.g. the optimum of a neighbouring l2); empty: every feature
    // adds about one unit of cost per trip.
    Eigen::VectorXd start;
    // Called after every iteration with theta; its value (a validation NLL per trip) goes
    // into the history. None: the history has NaN there.
    std::function<double(const Eigen::VectorXd& theta)> validation;
    // Where the evaluations run (the train and validation likelihoods' alike); empty: here.
    Evaluator evaluator;
    // Called after every iteration with theta and the history so far (a checkpoint's hook).
    std::function<void(const Eigen::VectorXd& theta, const std::vector<IterationRecord>& history)>
        after_iteration;
};

// options.evaluator's evaluation, or the likelihood's own.
Evaluation evaluate(const Likelihood& likelihood, const Eigen::VectorXd& theta,
                    const TrainOptions& options);

struct TrainResult {
    TrainStatus status = TrainStatus::numerical_problem;
    std::string message;
    Eigen::VectorXd theta;
    int iterations = 0;
    int evaluations = 0;
    double loss = 0;          // per trip, with the L2 term
    double nll_per_trip = 0;  // without it
    double projected_gradient_norm = 0;
    double seconds = 0;
    std::vector<IterationRecord> history;  // one per iteration
};

TrainResult train(const Likelihood& likelihood, const TrainOptions& options);

struct L2Selection {
    double l2 = 0;
    TrainResult result;
    std::vector<std::pair<double, double>> grid;          // (l2, validation NLL per trip)
    double validation_nll = 0;                            // per trip, at result.theta
    std::vector<std::vector<IterationRecord>> histories;  // of each l2 of the grid
};
// A λ-grid run under way, as a checkpoint keeps it: the results of the λs finished (in grid
// order) and the last iterate and history of the one being trained (empty: none begun).
struct L2Checkpoint {
    std::vector<TrainResult> finished;
    Eigen::VectorXd current;
    std::vector<IterationRecord> current_history;
};
// Trains once per l2 in `grid`, each run starting from the previous one's optimum, and keeps
// the best by validation NLL per trip; with several λs they are fitted to ranking_decrease and
// the best one is fitted on, as one run more. From `resume` it goes on where that run stopped (the
// λ under way restarts L-BFGS-B from its last iterate: the same optimum, within the
// tolerance); `save` is called after every iteration and every λ with the state to resume from.
L2Selection select_l2(const Likelihood& train_set, const Likelihood& validation,
                      const std::vector<double>& grid, const TrainOptions& options,
                      const L2Checkpoint& resume = {},
                      const std::function<void(const L2Checkpoint&)>& save = {});

}  // namespace routepref::maxent
