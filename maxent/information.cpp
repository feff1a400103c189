#include "maxent/information.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

namespace routepref::maxent {

Eigen::MatrixXd observed_information(const Likelihood& likelihood, const Eigen::VectorXd& theta,
                                     int threads, const Evaluator& evaluator) {
    const Eigen::Index k = theta.size();
    // column j from the gradients at points[2j] and points[2j + 1], `step` apart
    std::vector<Eigen::VectorXd> points;
    std::vector<double> steps;
    for (Eigen::Index j = 0; j < k; ++j) {
        // about the cube root of the double epsilon, relative: the central difference's
        // truncation and rounding errors balance there
        const double step = 1e-5 * std::max(1.0, std::abs(theta[j]));
        Eigen::VectorXd up = theta, down = theta;
        up[j] += step;
        const bool central = theta[j] - step >= 0;
        if (central) down[j] -= step;
        points.push_back(up);
        points.push_back(down);
        steps.push_back(central ? 2 * step : step);
    }
    std::vector<Evaluation> at;
    for (const auto& p : points)
        at.push_back(evaluator ? evaluator(likelihood, p, threads)
                               : likelihood.evaluate(p, threads));
    Eigen::MatrixXd h(k, k);
    for (Eigen::Index j = 0; j < k; ++j) {
        const auto& up = at[static_cast<std::size_t>(2 * j)];
        const auto& down = at[static_cast<std::size_t>(2 * j + 1)];
        if (!std::isfinite(up.nll) || !std::isfinite(down.nll))
            throw std::runtime_error("the likelihood diverges next to the estimate");
        h.col(j) = (up.gradient - down.gradient) / steps[static_cast<std::size_t>(j)];
    }
    return (h + h.transpose()) / 2;
}

Eigen::VectorXd standard_errors(const Eigen::MatrixXd& information, double l2) {
    const Eigen::Index k = information.rows();
    Eigen::VectorXd se = Eigen::VectorXd::Constant(k, std::numeric_limits<double>::quiet_NaN());
    if (k == 0) return se;
    // zero up to the central differences' rounding, relative to the best-identified weight
    const double floor = 1e-9 * std::max(1.0, information.diagonal().cwiseAbs().maxCoeff());
    std::vector<Eigen::Index> identified;
    for (Eigen::Index j = 0; j < k; ++j)
        if (information(j, j) > floor) identified.push_back(j);
    const auto n = static_cast<Eigen::Index>(identified.size());
    Eigen::MatrixXd block(n, n);
    for (Eigen::Index a = 0; a < n; ++a)
        for (Eigen::Index b = 0; b < n; ++b)
            block(a, b) = information(identified[a], identified[b]) + (a == b ? 2 * l2 : 0.0);
    const Eigen::LLT<Eigen::MatrixXd> llt(block);
    if (llt.info() != Eigen::Success) return se;
    const Eigen::MatrixXd inverse = llt.solve(Eigen::MatrixXd::Identity(n, n));
    for (Eigen::Index a = 0; a < n; ++a)
        se[identified[a]] = std::sqrt(std::max(0.0, inverse(a, a)));
    return se;
}

}  // namespace routepref::maxent
