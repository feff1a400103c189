// Weight recovery on a real network: trips sampled exactly from known weights on SUMO's
// Berlin-Adlershof network must give back those weights.
#include <gtest/gtest.h>

#include <filesystem>
#include <iomanip>
#include <iostream>

#include "maxent/sampler.hpp"
#include "maxent/trainer.hpp"
#include "tests/drt_profile.hpp"

namespace routepref::maxent {
namespace {

TEST(Recovery, DrtNetworkTwoThousandTrips) {
    ASSERT_TRUE(std::filesystem::exists(testing::kDrtNet)) << "run scripts/setup.sh";
    const auto g = testing::drt_graph();
    const auto f = graph::compute_features(g, testing::profile_features());
    const Eigen::VectorXd truth = testing::profile_weights();

    SampleOptions so;
    so.trips = 2000;
    so.seed = 42;
    so.min_distance_m = 300;
    const auto trips = sample_trips(g, f, truth, so);
    const std::vector<Trip> train_trips(trips.begin(), trips.begin() + 1600);
    const std::vector<Trip> held_out(trips.begin() + 1600, trips.end());
    const Likelihood train_lik(g, f, train_trips), test_lik(g, f, held_out);

    TrainOptions to;
    to.progress = &std::cerr;
    const TrainResult r = train(train_lik, to);
    EXPECT_EQ(r.status, TrainStatus::converged) << r.message;
    const double cosine = r.theta.dot(truth) / (r.theta.norm() * truth.norm());
    std::cerr << std::setprecision(6) << "learned " << r.theta.transpose() << "\ntruth   "
              << truth.transpose() << "\ncosine " << cosine << "\n";
    EXPECT_GE(cosine, 0.98);

    const double learned_nll = test_lik.evaluate(r.theta).nll / 400;
    const double truth_nll = test_lik.evaluate(truth).nll / 400;
    std::cerr << "held-out NLL per trip: learned " << learned_nll << ", truth " << truth_nll
              << "\n";
    EXPECT_LE(learned_nll, truth_nll * 1.01);
}

}  // namespace
}  // namespace routepref::maxent
