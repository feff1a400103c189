#include "importers/trace_split.hpp"

#include <gtest/gtest.h>

namespace routepref::importers {
namespace {

constexpr double kDegPerM = 1 / 111194.93;  // at the equator

// A point x metres east of (0, 0) at time t.
graph::GpsPoint at(double x, double t) { return {x * kDegPerM, 0, t}; }

TEST(SplitTrips, CutsAtGapsLongerThanTheLimit) {
    const std::vector<graph::GpsPoint> p = {at(0, 0),     at(10, 1),    at(20, 2),  // gap of 200 s
                                            at(500, 202), at(510, 203), at(520, 204)};
    const auto r = split_trips(p, {.max_gap_s = 120});
    ASSERT_EQ(r.size(), 2u);
    EXPECT_EQ(r[0].first, 0u);
    EXPECT_EQ(r[0].last, 2u);
    EXPECT_EQ(r[1].first, 3u);
    EXPECT_EQ(r[1].last, 5u);
    EXPECT_EQ(split_trips(p, {.max_gap_s = 300}).size(), 1u);
}

TEST(SplitTrips, CutsAtLongStopsAndKeepsShortOnes) {
    std::vector<graph::GpsPoint> p = {at(0, 0), at(100, 10), at(200, 20)};
    for (int k = 1; k <= 30; ++k) p.push_back(at(200 + (k % 3), 20 + 10 * k));  // 300 s stop
    p.push_back(at(300, 330)), p.push_back(at(400, 340));
    const auto r = split_trips(p, {.max_gap_s = 120, .max_stop_s = 180, .stop_radius_m = 30});
    ASSERT_EQ(r.size(), 2u);
    EXPECT_EQ(r[0].first, 0u);
    EXPECT_EQ(r[0].last, 2u);    // ends where the stop begins
    EXPECT_EQ(r[1].first, 32u);  // starts where it ends
    EXPECT_EQ(r[1].last, p.size() - 1);
    // a 300 s stop is no stop for a 600 s limit: one trip
    const auto one = split_trips(p, {.max_gap_s = 120, .max_stop_s = 600, .stop_radius_m = 30});
    ASSERT_EQ(one.size(), 1u);
    EXPECT_EQ(one[0].last, p.size() - 1);
}

TEST(SplitTrips, DropsPiecesOfOnePointAndParkingAtTheStart) {
    std::vector<graph::GpsPoint> p;
    for (int k = 0; k < 40; ++k) p.push_back(at(0, 10 * k));  // parked for 390 s
    p.push_back(at(100, 400)), p.push_back(at(200, 410));
    const auto r = split_trips(p);
    ASSERT_EQ(r.size(), 1u);
    EXPECT_EQ(r[0].first, 39u);
    EXPECT_EQ(split_trips({at(0, 0)}).size(), 0u);
}

}  // namespace
}  // namespace routepref::importers
