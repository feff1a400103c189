// Weight recovery on a real network: trips sampled exactly from known weights on SUMO's
// Berlin-Adlershof network must give back those weights.
#include <gtest/gtest.h>

#include <filesystem>
#include <iomanip>
#include <iostream>

#include "importers/network.hpp"
#include "maxent/move_cost.hpp"
#include "maxent/sampler.hpp"
#include "maxent/trainer.hpp"
#include "tests/drt_profile.hpp"
#include "tests/shared_data.hpp"

namespace routepref::maxent {
namespace {

// Each learned weight within `tolerance` of the truth, relative: a cosine alone forgives one
// weight off by 20 % (0.999 with turn_right 20 % high).
void expect_each_weight_near(const Eigen::VectorXd& learned, const Eigen::VectorXd& truth,
                             double tolerance) {
    ASSERT_EQ(learned.size(), truth.size());
    for (Eigen::Index k = 0; k < truth.size(); ++k)
        EXPECT_NEAR(learned[k], truth[k], tolerance * truth[k]) << "weight " << k;
}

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
    expect_each_weight_near(r.theta, truth, 0.1);  // measured: all within 4.4 %

    const double learned_nll = test_lik.evaluate(r.theta).nll / 400;
    const double truth_nll = test_lik.evaluate(truth).nll / 400;
    std::cerr << "held-out NLL per trip: learned " << learned_nll << ", truth " << truth_nll
              << "\n";
    EXPECT_LE(learned_nll, truth_nll * 1.01);
}

// The profile of issue 12: time and left turns only. On real networks its cycles of
// sub-metre edges cost almost nothing, so without the move cost Z is infinite; with it the
// profile samples and is learned back.
void expect_cheap_cycle_profile_recovered(const graph::RoadGraph& g, std::size_t n_trips) {
    const std::vector<std::string> names = {"travel_time", "turn_left"};
    const Eigen::VectorXd truth = (Eigen::VectorXd(2) << 0.1, 1.0).finished();
    SampleOptions so;
    so.trips = n_trips;
    so.seed = 3;
    so.min_distance_m = 300;
    EXPECT_THROW(sample_trips(g, graph::compute_features(g, names), truth, so), std::runtime_error);
    const auto f = model_features(g, names, convergent_move_cost(g));
    const auto trips = sample_trips(g, f, truth, so);
    const std::size_t n_train = n_trips * 4 / 5;
    const Likelihood lik(g, f, {trips.begin(), trips.begin() + static_cast<long>(n_train)});
    TrainOptions to;
    const TrainResult r = train(lik, to);
    EXPECT_EQ(r.status, TrainStatus::converged) << r.message;
    const double cosine = r.theta.dot(truth) / (r.theta.norm() * truth.norm());
    std::cerr << "move cost " << f.move_cost << ", learned " << r.theta.transpose() << ", cosine "
              << cosine << "\n";
    EXPECT_GE(cosine, 0.99);
    expect_each_weight_near(r.theta, truth, 0.1);
}

TEST(Recovery, TimeAndLeftTurnsOnDrtThanksToTheMoveCost) {
    ASSERT_TRUE(std::filesystem::exists(testing::kDrtNet)) << "run scripts/setup.sh";
    expect_cheap_cycle_profile_recovered(testing::drt_graph(), 2000);
}

TEST(Recovery, TimeAndLeftTurnsOnPortoThanksToTheMoveCost) {
    const std::string net = std::string(ROUTEPREF_SHARED_DIR) + "/data/porto/porto_drive.osm.pbf";
    ROUTEPREF_REQUIRE_SHARED(net);
    importers::Diagnostics diag;
    expect_cheap_cycle_profile_recovered(importers::load_network(net, {"passenger"}, diag), 1000);
}

}  // namespace
}  // namespace routepref::maxent
