#pragma once
// Bayesian IRL (Ramachandran & Amir 2007) with the MaxEnt likelihood of whole routes in place
// of its Boltzmann policy likelihood: the posterior
//   p(theta | trips) ∝ exp(-NLL(theta)) * prod_j rate_j exp(-rate_j theta_j),  theta >= 0,
// an exponential prior with mean 10 units of cost per trip per feature (rate_j = s_j / 10,
// s_j the feature's mean count per trip). The sampler is random-walk Metropolis started at the
// MaxEnt estimate (the posterior mode without the prior) that updates one weight per step
// (Metropolis within Gibbs, cycling through them): a Gaussian step of 2.4 times the weight's
// conditional standard deviation at the estimate (1 / sqrt of the observed information's
// diagonal, maxent/information.hpp), reflected at 0, which keeps it symmetric; a step where Z
// diverges is rejected. BIRL's PolicyWalk over a grid of rewards is replaced by this walk in
// the continuous weights; each step costs one evaluation of the exact likelihood. The model's
// weights are the posterior mean.
#include <Eigen/Core>
#include <cstdint>
#include <iosfwd>
#include <vector>

#include "graph/features.hpp"
#include "maxent/likelihood.hpp"

namespace routepref::baselines {

struct BirlOptions {
    int burn_in = 100;
    int samples = 400;
    std::uint64_t seed = 1;
    int threads = 0;
    std::ostream* progress = nullptr;
};
struct BirlResult {
    Eigen::VectorXd mean, sd, lower, upper;  // per feature; lower/upper: the 95 % interval
    Eigen::VectorXd start;                   // the MaxEnt estimate the chain started from
    double acceptance = 0;
    std::vector<Eigen::VectorXd> chain;  // the samples after burn-in
};
BirlResult bayesian_irl(const maxent::Likelihood& likelihood,
                        const graph::FeatureMatrices& features, const BirlOptions& options);

}  // namespace routepref::baselines
