#include "baselines/apprenticeship.hpp"

#include <LBFGSB.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <ostream>

#include "baselines/planning.hpp"

namespace routepref::baselines {

std::pair<Eigen::VectorXd, double> max_margin(const Eigen::MatrixXd& a) {
    // min |w|^2 / 2 s.t. A w >= 1, w >= 0. Its dual: max sum(alpha) - |(A^T alpha)+|^2 / 2 over
    // alpha >= 0, with w = (A^T alpha)+ (the multipliers of w >= 0 take the negative part).
    // Then t = 1 / |w| for the unit vector w / |w|. An infeasible primal has an unbounded
    // dual: alpha is boxed, and the answer is checked against the constraints.
    const auto m = a.rows();
    const auto k = a.cols();
    if (m == 0 || k == 0) return {Eigen::VectorXd::Zero(k), 0.0};
    const auto objective = [&](const Eigen::VectorXd& alpha, Eigen::VectorXd& grad) {
        const Eigen::VectorXd w = (a.transpose() * alpha).cwiseMax(0.0);
        grad = a * w - Eigen::VectorXd::Ones(m);
        return 0.5 * w.squaredNorm() - alpha.sum();
    };
    LBFGSpp::LBFGSBParam<double> param;
    param.epsilon = 1e-10;
    param.epsilon_rel = 0;
    param.max_iterations = 2000;
    param.max_linesearch = 60;
    LBFGSpp::LBFGSBSolver<double> solver(param);
    Eigen::VectorXd alpha = Eigen::VectorXd::Constant(m, 1e-3);
    double fx = 0;
    try {
        solver.minimize(objective, alpha, fx, Eigen::VectorXd::Zero(m),
                        Eigen::VectorXd::Constant(m, 1e8));
    } catch (const std::exception&) {
        // the line search stopped at a kink of (.)+: alpha is the best point found
    }
    const Eigen::VectorXd w = (a.transpose() * alpha).cwiseMax(0.0);
    const double norm = w.norm();
    if (!(norm > 0) || (a * w).minCoeff() < 1 - 1e-6) return {Eigen::VectorXd::Zero(k), 0.0};
    return {w / norm, 1 / norm};
}

ApprenticeshipResult apprenticeship(const graph::RoadGraph& graph,
                                    const graph::FeatureMatrices& features,
                                    const std::vector<maxent::Trip>& trips,
                                    const ApprenticeshipOptions& o) {
    const auto k = static_cast<Eigen::Index>(features.size());
    const Eigen::VectorXd raw_expert = expert_features(graph, features, trips);
    const Eigen::VectorXd scale = feature_scale(raw_expert);
    ApprenticeshipResult r;
    r.expert = raw_expert.cwiseQuotient(scale);
    const double epsilon = o.epsilon * std::max(r.expert.norm(), 1.0);
    Eigen::VectorXd edge_cost, transition_cost;
    // the least-cost policy under weights w on the scaled counts, and its mu
    const auto policy = [&](const Eigen::VectorXd& w) {
        const Eigen::VectorXd theta = w.cwiseQuotient(scale);
        graph::weight_costs(features, theta, edge_cost, transition_cost);
        const auto routes = least_cost_routes(graph, edge_cost, transition_cost, trips, o.threads);
        r.policies.push_back(theta);
        r.expectations.push_back(
            mean_features(graph, features, routes, trips).cwiseQuotient(scale));
    };
    // the start: every feature weighs the same on the scaled counts
    policy(Eigen::VectorXd::Constant(k, 1.0 / std::sqrt(static_cast<double>(k))));
    Eigen::VectorXd mubar = r.expectations.back();
    r.mixture = {1.0};
    for (int i = 1; i <= o.max_iterations; ++i) {
        Eigen::VectorXd w;
        double distance = 0;
        if (o.max_margin) {
            Eigen::MatrixXd a(static_cast<Eigen::Index>(r.expectations.size()), k);
            for (std::size_t j = 0; j < r.expectations.size(); ++j)
                a.row(static_cast<Eigen::Index>(j)) = (r.expectations[j] - r.expert).transpose();
            std::tie(w, distance) = max_margin(a);
        } else {
            w = mubar - r.expert;
            distance = w.norm();
            w = w.cwiseMax(0.0);
        }
        r.distance.push_back(distance);
        if (o.progress)
            *o.progress << (o.max_margin ? "maxmargin" : "projection") << " iteration " << i
                        << ": distance to the expert " << std::setprecision(4) << distance << "\n";
        if (distance <= epsilon) {
            r.reached_epsilon = true;
            break;
        }
        // the new policies no longer bring the expert nearer (w >= 0 cannot reach it)
        if (r.distance.size() >= 2 && distance >= r.distance[r.distance.size() - 2] * (1 - 1e-9))
            break;
        if (!(w.maxCoeff() > 0)) break;  // no weights >= 0 separate the expert any more
        policy(w);
        if (!o.max_margin) {
            // mubar moves to mu_E's projection onto the segment from mubar to the new mu
            const Eigen::VectorXd d = r.expectations.back() - mubar;
            const double dd = d.squaredNorm();
            const double c = dd > 0 ? std::clamp(d.dot(r.expert - mubar) / dd, 0.0, 1.0) : 0.0;
            mubar += c * d;
            for (auto& m : r.mixture) m *= 1 - c;
            r.mixture.push_back(c);
        }
    }
    // the policy nearest to the expert
    std::size_t best = 0;
    for (std::size_t j = 1; j < r.expectations.size(); ++j)
        if ((r.expectations[j] - r.expert).norm() < (r.expectations[best] - r.expert).norm())
            best = j;
    r.theta = r.policies[best];
    return r;
}

}  // namespace routepref::baselines
