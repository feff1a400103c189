// The validation experiment of sim/validation: the verdict's rules at their thresholds, and
// one small run on SUMO's DRT network checked against the store it filled and against what
// 5 m GPS noise allows.
#include "sim/validation.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "pipeline/network.hpp"

namespace routepref::sim {
namespace {

TEST(Verdict, EachRuleFailsJustBelowItsThreshold) {
    EXPECT_TRUE(verdict_reasons(0.95, 0.90, 0.85).empty());
    EXPECT_EQ(verdict_reasons(0.9499, 0.95, 0.5),
              std::vector<std::string>{"cosine(learned, true) below 0.95"});
    EXPECT_EQ(verdict_reasons(0.99, 0.8999, 0.5),
              std::vector<std::string>{"distance match of the learned routes below 90 %"});
    EXPECT_EQ(verdict_reasons(0.99, 0.92, 0.8701),
              std::vector<std::string>{
                  "learned routes not clearly closer to the drivers' than shortest time"});
    EXPECT_EQ(verdict_reasons(0.5, 0.5, 0.6).size(), 3u);
}

TEST(Validation, ASmallDrtRunMatchesItsStoreAndRepeatsWithoutAddingAnything) {
    const auto db_path =
        (std::filesystem::temp_directory_path() / "routepref_validation_test.db").string();
    for (const char* ext : {"", "-wal", "-shm"}) std::filesystem::remove(db_path + ext);
    const auto net =
        pipeline::load_network("/usr/share/sumo/tools/game/DRT/osm.net.xml", "passenger");
    const pipeline::Profile p{"cautious",
                              {"travel_time", "traffic_light", "turn_left", "turn_uturn"},
                              {0.1, 1.0, 1.2, 3.0}};
    ValidationSettings s;
    s.simulation.vehicles = 1000;
    s.simulation.seed = 9;
    s.l2 = 0;
    store::Database db(db_path);
    const auto r = validate(db, net, p, s);

    // the simulation as stored
    std::size_t stored = 0;
    for (const auto& t : db.traces(0, false)) stored += t.file == r.simulation.file.path;
    EXPECT_EQ(r.simulation.stored, stored);
    EXPECT_EQ(r.simulation.stored + r.simulation.not_arrived + r.simulation.teleported, 1000u);
    EXPECT_EQ(r.matching.traces, stored);
    // 5 m noise at 1 Hz: the matcher recovers nearly all of the true routes (the demo: 0.99)
    EXPECT_GT(r.true_length_matched, 0.97);
    EXPECT_LE(r.true_length_matched, 1.0);
    EXPECT_EQ(r.training.model.name, "validate-cautious");
    EXPECT_EQ(r.learned, r.training.model.weights);
    // Each weight near the truth (measured: travel_time -10 %, traffic_light -3 %, turn_left
    // -7 %, turn_uturn +20 %). U-turns are rare in 1000 trips and the matched U-turns are the
    // noisiest part of a trace, so that weight is looser.
    const double tolerance[] = {0.15, 0.15, 0.15, 0.25};
    for (std::size_t k = 0; k < r.learned.size(); ++k)
        EXPECT_NEAR(r.learned[k], r.truth[k], tolerance[k] * r.truth[k]) << r.features[k];
    // and the learned weights explain the held-out true routes about as well as the truth
    // (learned from matched traces, not the true routes: measured 5.1 % above)
    EXPECT_LE(*r.routes[0].nll_per_trip, *r.routes[1].nll_per_trip * 1.08);
    ASSERT_EQ(r.routes.size(), 3u);
    EXPECT_EQ(r.routes[1].method, "true_profile");
    EXPECT_TRUE(r.routes[0].nll_per_trip && r.routes[1].nll_per_trip);
    EXPECT_FALSE(r.routes[2].nll_per_trip);
    // the true profile explains its own drivers' routes better than the clock does
    EXPECT_GT(r.routes[1].distance_match, r.routes[2].distance_match);
    EXPECT_EQ(
        r.reproduces_drivers,
        verdict_reasons(r.cosine, r.routes[0].distance_match, r.routes[2].distance_match).empty());
    // the test trips driven again: SUMO drives the demonstrations it drove before
    ASSERT_TRUE(r.driven_demonstrations && r.driven_learned && r.driven_shortest_time);
    EXPECT_EQ(r.driven_demonstrations->arrived, r.driven_demonstrations->vehicles);
    EXPECT_GT(r.driven_demonstrations->vehicles, 20u);
    const auto j = r.to_json();
    EXPECT_EQ(j["reproduces_drivers"], r.reproduces_drivers);
    EXPECT_EQ(j["simulation"]["traces_stored"], stored);

    // the same experiment again: nothing simulated, nothing matched twice, same weights
    s.drive_again = false;
    const auto again = validate(db, net, p, s);
    EXPECT_TRUE(again.simulation.already_stored);
    EXPECT_EQ(again.simulation.stored, stored);
    EXPECT_EQ(again.matching.traces, 0u);
    EXPECT_EQ(again.learned, r.learned);
    EXPECT_FALSE(again.driven_demonstrations);
    EXPECT_FALSE(again.to_json().contains("driven"));
}

}  // namespace
}  // namespace routepref::sim
