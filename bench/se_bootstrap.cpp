// Standard errors of MaxEnt against the parametric bootstrap (issue 16). TRIPS trips of at
// least 500 m are sampled on the largest strongly connected component of NET from PROFILE's
// weights; MaxEnt is fitted (λ = 0) and its standard errors taken from the observed
// information (maxent/information.hpp, what `train` stores). Then REFITS times: as many
// trips sampled from the estimate θ̂ (seeds 1001, 1002, ...), refitted. Per feature: θ̂, the
// standard error, the spread (sample standard deviation) of the refits and their ratio.
// Usage: se_bootstrap NET PROFILE TRIPS REFITS -> JSON on stdout, progress on stderr
#include <chrono>
#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>

#include "bench/largest_component.hpp"
#include "maxent/information.hpp"
#include "maxent/move_cost.hpp"
#include "maxent/sampler.hpp"
#include "maxent/trainer.hpp"
#include "pipeline/profile.hpp"

using namespace routepref;

int main(int argc, char** argv) {
    if (argc != 5) {
        std::cerr << "usage: se_bootstrap NET PROFILE TRIPS REFITS\n";
        return 2;
    }
    const auto profile = pipeline::read_profile(argv[2]);
    const std::size_t n_trips = std::stoul(argv[3]);
    const int refits = std::stoi(argv[4]);
    const auto g = bench::largest_component(argv[1]);
    const auto f = maxent::model_features(g, profile.features, maxent::convergent_move_cost(g));

    auto sample = [&](const Eigen::VectorXd& theta, std::uint64_t seed) {
        maxent::SampleOptions so;
        so.trips = n_trips;
        so.seed = seed;
        so.min_distance_m = 500;
        return maxent::sample_trips(g, f, theta, so);
    };
    auto fit = [&](const std::vector<maxent::Trip>& trips) {
        const maxent::Likelihood lik(g, f, trips);
        maxent::TrainOptions to;
        to.l2 = 0;
        const auto r = maxent::train(lik, to);
        if (r.status != maxent::TrainStatus::converged)
            throw std::runtime_error("a fit did not converge: " + r.message);
        return std::make_pair(r.theta,
                              maxent::standard_errors(maxent::observed_information(lik, r.theta)));
    };
    const auto t0 = std::chrono::steady_clock::now();
    const auto [estimate, se] = fit(sample(profile.theta(), 1));
    std::vector<Eigen::VectorXd> refitted;
    for (int b = 0; b < refits; ++b) {
        std::cerr << "refit " << b + 1 << " of " << refits << " ...\n";
        refitted.push_back(fit(sample(estimate, 1001 + static_cast<std::uint64_t>(b))).first);
    }
    nlohmann::json rows = nlohmann::json::array();
    double worst = 0;
    for (Eigen::Index j = 0; j < estimate.size(); ++j) {
        double mean = 0, var = 0;
        for (const auto& t : refitted) mean += t[j] / refits;
        for (const auto& t : refitted) var += (t[j] - mean) * (t[j] - mean) / (refits - 1);
        const double spread = std::sqrt(var), ratio = se[j] / spread;
        worst = std::max(worst, std::abs(ratio - 1));
        rows.push_back({{"feature", profile.features[static_cast<std::size_t>(j)]},
                        {"true", profile.theta()[j]},
                        {"estimate", estimate[j]},
                        {"standard_error", se[j]},
                        {"bootstrap_spread", spread},
                        {"bootstrap_mean", mean},
                        {"ratio", ratio}});
    }
    std::cout << nlohmann::json{{"network", argv[1]},
                                {"edges", g.num_edges()},
                                {"trips", n_trips},
                                {"refits", refits},
                                {"features", rows},
                                {"largest_relative_difference", worst},
                                {"seconds", std::chrono::duration<double>(
                                                std::chrono::steady_clock::now() - t0)
                                                .count()}}
                     .dump(2)
              << "\n";
}
