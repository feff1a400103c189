#include "maxent/information.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace routepref::maxent {

Eigen::MatrixXd observed_information(const Likelihood& likelihood, const Eigen::VectorXd& theta,
                                     int threads) {
    const Eigen::Index k = theta.size();
    Eigen::MatrixXd h(k, k);
    auto gradient = [&](const Eigen::VectorXd& t) {
        const auto ev = likelihood.evaluate(t, threads);
        if (!std::isfinite(ev.nll))
            throw std::runtime_error("the likelihood diverges next to the estimate");
        return ev.gradient;
    };
    for (Eigen::Index j = 0; j < k; ++j) {
        // about the cube root of the double epsilon, relative: the central difference's
        // truncation and rounding errors balance there
        const double step = 1e-5 * std::max(1.0, std::abs(theta[j]));
        Eigen::VectorXd up = theta, down = theta;
        up[j] += step;
        if (theta[j] - step >= 0) {
            down[j] -= step;
            h.col(j) = (gradient(up) - gradient(down)) / (2 * step);
        } else {
            h.col(j) = (gradient(up) - gradient(theta)) / step;
        }
    }
    return (h + h.transpose()) / 2;
}

Eigen::VectorXd standard_errors(const Eigen::MatrixXd& information) {
    const Eigen::Index k = information.rows();
    const Eigen::LLT<Eigen::MatrixXd> llt(information);
    if (llt.info() != Eigen::Success)
        return Eigen::VectorXd::Constant(k, std::numeric_limits<double>::quiet_NaN());
    const Eigen::MatrixXd inverse = llt.solve(Eigen::MatrixXd::Identity(k, k));
    return inverse.diagonal().cwiseMax(0).cwiseSqrt();
}

}  // namespace routepref::maxent
