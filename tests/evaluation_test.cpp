// Held-out evaluation on trips sampled from a known profile on the DRT network: the learned
// model must recommend routes like the drivers' own profile does, clearly better than
// shortest time, and predict destinations better than the prior alone.
#include "predict/evaluation.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <iostream>

#include "maxent/sampler.hpp"
#include "maxent/trainer.hpp"
#include "tests/drt_profile.hpp"

namespace routepref::predict {
namespace {

TEST(Evaluation, DrtLearnedRoutesAndDestinations) {
    ASSERT_TRUE(std::filesystem::exists(testing::kDrtNet)) << "run scripts/setup.sh";
    const auto g = testing::drt_graph();
    const auto f = graph::compute_features(g, testing::profile_features());
    const Eigen::VectorXd truth = testing::profile_weights();
    maxent::SampleOptions so;
    so.trips = 2000;
    so.seed = 11;
    so.min_distance_m = 300;
    const auto trips = maxent::sample_trips(g, f, truth, so);
    const std::vector<maxent::Trip> train(trips.begin(), trips.begin() + 1600);
    const std::vector<maxent::Trip> test(trips.begin() + 1600, trips.end());
    const auto fit = maxent::train(maxent::Likelihood(g, f, train), {});
    ASSERT_EQ(fit.status, maxent::TrainStatus::converged) << fit.message;

    const RouteModel learned(g, f, fit.theta), true_model(g, f, truth);
    const auto time_f = graph::compute_features(g, {"travel_time"});
    const auto length_f = graph::compute_features(g, {"length"});
    const RouteModel fastest(g, time_f, Eigen::VectorXd::Ones(1)),
        shortest(g, length_f, Eigen::VectorXd::Ones(1));
    auto by = [](const RouteModel& m) {
        return [&m](graph::EdgeIndex o, graph::EdgeIndex d) { return m.most_likely(o, d); };
    };
    const auto r_learned = evaluate_routes(g, "model", by(learned), test, &learned);
    const auto r_truth = evaluate_routes(g, "true profile", by(true_model), test, &true_model);
    const auto r_time = evaluate_routes(g, "shortest time", by(fastest), test);
    const auto r_length = evaluate_routes(g, "shortest distance", by(shortest), test);
    for (const auto* r : {&r_learned, &r_truth, &r_time, &r_length})
        std::cerr << r->method << ": distance match " << r->distance_match << ", >=90% "
                  << r->share_90 << ", exact " << r->exact << "\n";
    EXPECT_GE(r_learned.distance_match, r_time.distance_match + 0.05);
    EXPECT_GE(r_learned.distance_match, r_length.distance_match + 0.05);
    EXPECT_NEAR(r_learned.distance_match, r_truth.distance_match, 0.02);
    EXPECT_NEAR(*r_learned.nll_per_trip, *r_truth.nll_per_trip, 0.01 * *r_truth.nll_per_trip);

    std::vector<double> counts(g.num_edges(), 0.0);
    for (const auto& t : train) counts[t.edges.back().value()] += 1;
    const auto prior = DestinationPrior::from_counts(counts);
    DestinationPredictor predictor(g, learned.path_sums(), prior);
    const auto dest = evaluate_destinations(g, predictor, prior, test, {0.2, 0.4, 0.6, 0.8});
    ASSERT_EQ(dest.size(), 12u);  // model, prior, here per fraction
    for (std::size_t i = 0; i < dest.size(); i += 3) {
        const auto &model = dest[i], &base = dest[i + 1], &here = dest[i + 2];
        ASSERT_EQ(model.method, "model");
        ASSERT_EQ(base.method, "prior");
        ASSERT_EQ(here.method, "here");
        std::cerr << "after " << model.fraction << ": top-5 model " << *model.top5 << " prior "
                  << *base.top5 << "; error " << model.mean_error_m << " m vs " << base.mean_error_m
                  << " m, here " << here.mean_error_m << " m\n";
        EXPECT_GT(*model.top5, *base.top5) << "fraction " << model.fraction;
        EXPECT_LT(model.mean_error_m, base.mean_error_m) << "fraction " << model.fraction;
        EXPECT_FALSE(here.top1.has_value());
    }
}

}  // namespace
}  // namespace routepref::predict
