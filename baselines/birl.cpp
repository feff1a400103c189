#include "baselines/birl.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <ostream>
#include <random>

#include "maxent/information.hpp"
#include "maxent/trainer.hpp"

namespace routepref::baselines {

BirlResult bayesian_irl(const maxent::Likelihood& likelihood,
                        const graph::FeatureMatrices& features, const BirlOptions& o) {
    const auto k = static_cast<Eigen::Index>(features.size());
    const double trips = static_cast<double>(std::max<std::size_t>(likelihood.num_trips(), 1));
    const Eigen::VectorXd scale =
        (likelihood.observed_total().array() > 0)
            .select(likelihood.observed_total() / trips, Eigen::VectorXd::Ones(k));
    const Eigen::VectorXd rate = scale / 10;
    const auto log_posterior = [&](const Eigen::VectorXd& theta) {
        if ((theta.array() < 0).any()) return -std::numeric_limits<double>::infinity();
        const auto e = likelihood.evaluate(theta, o.threads);
        if (e.diverged || !std::isfinite(e.nll)) return -std::numeric_limits<double>::infinity();
        return -e.nll - rate.dot(theta);
    };

    BirlResult r;
    maxent::TrainOptions to;
    to.threads = o.threads;
    r.start = maxent::train(likelihood, to).theta;
    // One weight at a time (Metropolis within Gibbs), so that a step reflected at 0 stays
    // symmetric: with weights at the bound, a joint proposal would land below 0 in one of them
    // nearly always (on Porto, no step of 400 was accepted). The step of weight j is 2.4 times
    // its conditional standard deviation 1 / sqrt(H_jj) (Gelman, Roberts & Gilks 1996); a
    // weight the trips do not identify moves by its prior's scale.
    const Eigen::MatrixXd h = maxent::observed_information(likelihood, r.start, o.threads);
    Eigen::VectorXd step(k);
    for (Eigen::Index j = 0; j < k; ++j)
        step[j] = 2.4 / std::sqrt(std::max(h(j, j), 0.0) + rate[j] * rate[j]);

    std::mt19937_64 rng(o.seed);
    std::normal_distribution<double> normal;
    std::uniform_real_distribution<double> uniform;
    Eigen::VectorXd theta = r.start;
    double current = log_posterior(theta);
    std::size_t accepted = 0;
    const int steps = o.burn_in + o.samples;
    for (int s = 0; s < steps; ++s) {
        const auto j = static_cast<Eigen::Index>(s % k);
        Eigen::VectorXd proposal = theta;
        proposal[j] = std::abs(theta[j] + step[j] * normal(rng));
        const double u = uniform(rng);
        const double next = log_posterior(proposal);
        if (std::log(u) < next - current) {
            theta = proposal, current = next;
            if (s >= o.burn_in) ++accepted;
        }
        if (s >= o.burn_in) r.chain.push_back(theta);
        if (o.progress && (s + 1) % 100 == 0)
            *o.progress << "birl step " << s + 1 << " of " << steps << "\n";
    }
    const auto n = static_cast<double>(r.chain.size());
    r.acceptance = n > 0 ? static_cast<double>(accepted) / n : 0.0;
    r.mean = Eigen::VectorXd::Zero(k), r.sd = Eigen::VectorXd::Zero(k);
    r.lower = r.upper = Eigen::VectorXd::Zero(k);
    for (const auto& c : r.chain) r.mean += c / n;
    for (const auto& c : r.chain) r.sd += (c - r.mean).cwiseAbs2() / std::max(n - 1, 1.0);
    r.sd = r.sd.cwiseSqrt();
    for (Eigen::Index j = 0; j < k; ++j) {
        std::vector<double> v;
        for (const auto& c : r.chain) v.push_back(c[j]);
        std::sort(v.begin(), v.end());
        if (v.empty()) continue;
        const auto at = [&](double q) {
            return v[std::min(v.size() - 1, static_cast<std::size_t>(q * (v.size() - 1) + 0.5))];
        };
        r.lower[j] = at(0.025), r.upper[j] = at(0.975);
    }
    if (o.progress)
        *o.progress << "birl: " << r.chain.size() << " samples, acceptance " << std::setprecision(3)
                    << r.acceptance << "\n";
    return r;
}

}  // namespace routepref::baselines
