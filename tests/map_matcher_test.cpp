#include "matching/map_matcher.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <random>
#include <tuple>
#include <unordered_set>

#include "graph/shortest_path.hpp"
#include "importers/kubicka.hpp"
#include "importers/sumo_net.hpp"
#include "tests/shared_data.hpp"

namespace routepref::matching {
namespace {

using namespace routepref::importers;

// GPS points at these positions, at these times (all 0 without: no outlier check).
std::vector<graph::GpsPoint> gps(const std::vector<graph::LonLat>& at,
                                 const std::vector<double>& times = {}) {
    std::vector<graph::GpsPoint> out;
    for (std::size_t i = 0; i < at.size(); ++i)
        out.push_back({at[i].lon, at[i].lat, times.empty() ? 0.0 : times[i]});
    return out;
}

using graph::EdgeIndex;

const std::string kDrt = "/usr/share/sumo/tools/game/DRT/osm.net.xml";

// Points every `step` metres along a route's lon/lat shape, with Gaussian noise of sigma metres.
std::vector<graph::LonLat> trace_along(const graph::RoadGraph& g,
                                       const std::vector<EdgeIndex>& route, double step,
                                       double sigma, unsigned seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> noise(0, sigma);
    std::vector<graph::LonLat> out;
    double carry = 0;
    for (auto e : route) {
        const auto s = g.shape_lonlat(e);
        for (std::size_t i = 0; i + 1 < s.size(); ++i) {
            const double len = graph::haversine_m(s[i], s[i + 1]);
            for (double d = carry; d < len; d += step) {
                const double u = d / len;
                const double kx = 111319.49 * std::cos(s[i].lat * M_PI / 180), ky = 110574.27;
                out.push_back({s[i].lon + u * (s[i + 1].lon - s[i].lon) + noise(rng) / kx,
                               s[i].lat + u * (s[i + 1].lat - s[i].lat) + noise(rng) / ky});
                carry = d + step - len;
            }
            if (len <= carry) carry -= len;
        }
    }
    return out;
}

TEST(MapMatcher, RecoversASimulatedRouteOnDrt) {
    ASSERT_TRUE(std::filesystem::exists(kDrt)) << "run scripts/setup.sh";
    Diagnostics diag;
    const auto g = read_sumo_net(kDrt, {}, diag);
    const MapMatcher matcher(g);
    const auto comp = graph::strong_components(g);
    Eigen::VectorXd time(g.num_edges());
    for (std::uint32_t e = 0; e < g.num_edges(); ++e) time[e] = g.travel_time_s(EdgeIndex(e));
    const Eigen::VectorXd no_turns = Eigen::VectorXd::Zero(g.num_transitions());
    std::mt19937 rng(3);
    double total = 0, matched = 0, got_all = 0, got_true = 0;
    for (int trip = 0; trip < 20; ++trip) {
        EdgeIndex a(0), b(0);
        do {
            a = EdgeIndex(rng() % g.num_edges()), b = EdgeIndex(rng() % g.num_edges());
        } while (comp.component[a.value()] != 0 || comp.component[b.value()] != 0 || a == b);
        const auto route = graph::shortest_path(g, time, no_turns, a, b)->edges;
        const auto result = matcher.match(gps(trace_along(g, route, 10, 5, trip)));
        ASSERT_FALSE(result.spans.empty());
        std::unordered_set<std::uint32_t> got;
        for (const auto& span : result.spans) {
            for (std::size_t i = 1; i < span.edges.size(); ++i)  // the matched path is connected
                EXPECT_TRUE(g.find_transition(span.edges[i - 1], span.edges[i])) << trip;
            for (auto e : span.edges) got.insert(e.value());
        }
        // the first and last edges may be cut short by the sampling; score the inner ones
        for (std::size_t i = 1; i + 1 < route.size(); ++i) {
            total += g.length_m(route[i]);
            if (got.count(route[i].value())) matched += g.length_m(route[i]);
        }
        // precision: matched length that is on the route driven
        for (auto e : got) {
            got_all += g.length_m(EdgeIndex(e));
            if (std::find(route.begin(), route.end(), EdgeIndex(e)) != route.end())
                got_true += g.length_m(EdgeIndex(e));
        }
    }
    std::cerr << "recall " << matched / total << ", precision " << got_true / got_all << "\n";
    EXPECT_GE(matched / total, 0.98);
    EXPECT_GE(got_true / got_all, 0.98);
}

TEST(MapMatcher, SplitsWhereNoRouteExistsInsteadOfBridging) {
    Diagnostics diag;
    const auto g = read_sumo_net(std::string(ROUTEPREF_DATA_DIR) + "/cross.net.xml", {}, diag);
    const MapMatcher matcher(g);
    // along WC towards the centre, then far east on CE: reachable; then a point 5 km away
    const auto wc = g.shape_lonlat(*g.find_edge("WC"));
    const auto ce = g.shape_lonlat(*g.find_edge("CE"));
    std::vector<graph::LonLat> pts = {
        wc[0], {(wc[0].lon + wc[1].lon) / 2, wc[0].lat}, ce[1], {ce[1].lon + 0.05, ce[1].lat}};
    const auto r = matcher.match(gps(pts));
    ASSERT_EQ(r.spans.size(), 1u);
    EXPECT_TRUE(r.unmatched.empty());
    EXPECT_EQ(r.outside, std::vector<std::size_t>{3});  // 4 km beyond the map's last road
    EXPECT_EQ(r.spans[0].edges, (std::vector<EdgeIndex>{*g.find_edge("WC"), *g.find_edge("CE")}));
    // EC -> ... -> CN: no movement from EC leads to CN (only to CW), so the trace splits
    const auto ec = g.shape_lonlat(*g.find_edge("EC"));
    const auto cn = g.shape_lonlat(*g.find_edge("CN"));
    const auto r2 = matcher.match(gps({ec[0], cn[1]}));
    EXPECT_EQ(r2.breaks, 1u);
    EXPECT_EQ(r2.spans.size(), 2u);
}

TEST(MapMatcher, DropsGpsJumpsThatWouldNeedAnImpossibleSpeed) {
    Diagnostics diag;
    const auto g = read_sumo_net(std::string(ROUTEPREF_DATA_DIR) + "/cross.net.xml", {}, diag);
    const MapMatcher matcher(g);
    const auto wc = g.shape_lonlat(*g.find_edge("WC"));
    const auto ce = g.shape_lonlat(*g.find_edge("CE"));
    // 1 s apart; the third point jumps 200 m north, onto CN (200 m/s), and the fourth is back
    // on CE: kept, it would make the route turn north
    const std::vector<graph::LonLat> pts = {
        wc[0], {(wc[0].lon + wc[1].lon) / 2, wc[0].lat}, {wc[1].lon, wc[1].lat + 0.0018}, ce[1]};
    const auto with_times = matcher.match(gps(pts, {0, 4, 5, 12}));
    EXPECT_EQ(with_times.outliers, 1u);
    EXPECT_EQ(with_times.unmatched, std::vector<std::size_t>{2});
    ASSERT_EQ(with_times.spans.size(), 1u);
    EXPECT_EQ(with_times.spans[0].last_point, 3u);  // numbered as the caller's points
    EXPECT_EQ(with_times.spans[0].edges,
              (std::vector<EdgeIndex>{*g.find_edge("WC"), *g.find_edge("CE")}));
}

// Two parallel one-way roads 20 m apart running east from lon 0 at lat 0, each edge 1000 m
// long, optionally followed by a second edge on road a.
graph::RoadGraph parallel_roads() {
    constexpr double kDegPerM = 1 / 111194.93;  // haversine metres per degree at the equator
    graph::RoadGraphBuilder b;
    auto road = [&](const std::string& id, double x0, double lat_m) {
        graph::EdgeSpec e;
        e.id = id;
        e.from_junction = id + "0";
        e.to_junction = id + "1";
        e.length_m = 1000;
        e.speed_mps = 10;
        e.shape_lonlat = {{x0 * kDegPerM, lat_m * kDegPerM},
                          {(x0 + 1000) * kDegPerM, lat_m * kDegPerM}};
        e.shape_xy = {{x0, lat_m}, {x0 + 1000, lat_m}};
        return b.add_edge(e);
    };
    const auto a1 = road("a1", 0, 0), a2 = road("a2", 1000, 0);
    road("b1", 0, 20);
    b.add_transition(a1, a2, graph::TurnClass::straight);
    return std::move(b).build();
}

TEST(MapMatcher, ConfidenceIsThePosteriorOfTheChosenCandidates) {
    const auto g = parallel_roads();
    const MapMatcher matcher(g);
    constexpr double kDegPerM = 1 / 111194.93;
    // exactly midway between a1 and b1: both roads explain the points equally well
    const auto mid =
        matcher.match(gps({{100 * kDegPerM, 10 * kDegPerM}, {300 * kDegPerM, 10 * kDegPerM}}));
    ASSERT_EQ(mid.spans.size(), 1u);
    EXPECT_NEAR(mid.spans[0].confidence, 0.5, 1e-9);
    // on a1, then on to a2, which only a1 leads to: b1 is ruled out by the route
    const auto on_a = matcher.match(gps(
        {{100 * kDegPerM, 6 * kDegPerM}, {900 * kDegPerM, 6 * kDegPerM}, {1500 * kDegPerM, 0}}));
    ASSERT_EQ(on_a.spans.size(), 1u);
    EXPECT_EQ(on_a.spans[0].edges,
              (std::vector<EdgeIndex>{*g.find_edge("a1"), *g.find_edge("a2")}));
    EXPECT_NEAR(on_a.spans[0].confidence, 1.0, 1e-6);
}

// A straight edge from `from` to `to` (metres; lon/lat placed at the equator, 0/0), its length
// the distance, between junctions j0 and j1 (default: its id with 0 and 1).
graph::EdgeIndex straight_road(graph::RoadGraphBuilder& b, const std::string& id, graph::XY from,
                               graph::XY to, std::string j0 = "", std::string j1 = "") {
    constexpr double kDegPerM = 1 / 111194.93;
    graph::EdgeSpec e;
    e.id = id;
    e.from_junction = j0.empty() ? id + "0" : j0;
    e.to_junction = j1.empty() ? id + "1" : j1;
    e.length_m = std::hypot(to.x - from.x, to.y - from.y);
    e.speed_mps = 10;
    e.shape_xy = {from, to};
    e.shape_lonlat = {{from.x * kDegPerM, from.y * kDegPerM}, {to.x * kDegPerM, to.y * kDegPerM}};
    return b.add_edge(e);
}

// Hand-computed: a hairpin. "out" runs east 600 m, "across" 100 m north, "back" 600 m west; the
// fixes lie at x = 300 on out and on back, 98 m apart, so the route between their candidates
// is 300 + 100 + 300 = 700 m, beyond the first bound (2 * 98 + 200 = 396 m). 20 s apart, the
// wide bound is 40 m/s * 20 s + 2 * 50 m = 900 m and the hairpin is matched; 10 s apart it is
// 500 m, and without times there is only the first bound: the trace breaks.
TEST(MapMatcher, SparseFixesFindADetourThatFitsTheTimeBetweenThem) {
    constexpr double kDegPerM = 1 / 111194.93;
    graph::RoadGraphBuilder b;
    const auto out = straight_road(b, "out", {0, 0}, {600, 0}, "a", "b");
    const auto across = straight_road(b, "across", {600, 0}, {600, 100}, "b", "c");
    const auto back = straight_road(b, "back", {600, 100}, {0, 100}, "c", "d");
    b.add_transition(out, across, graph::TurnClass::left);
    b.add_transition(across, back, graph::TurnClass::left);
    const auto g = std::move(b).build();
    const MapMatcher matcher(g);
    const std::vector<graph::LonLat> fixes = {{300 * kDegPerM, 1 * kDegPerM},
                                              {300 * kDegPerM, 99 * kDegPerM}};
    const auto slow = matcher.match(gps(fixes, {0, 20}));
    EXPECT_EQ(slow.breaks, 0u);
    ASSERT_EQ(slow.spans.size(), 1u);
    EXPECT_EQ(slow.spans[0].edges, (std::vector<EdgeIndex>{out, across, back}));
    const auto fast = matcher.match(gps(fixes, {0, 10}));
    EXPECT_EQ(fast.breaks, 1u);
    EXPECT_EQ(fast.spans.size(), 2u);
    EXPECT_EQ(matcher.match(gps(fixes)).breaks, 1u);
}

// Road a runs east along y = 0 (a1 to x = 500, then a2), road c west along y = 60, unconnected.
// The middle of three fixes 15 s apart lies 2 m from c and 58 m from a (beyond the 50 m radius):
// no route reaches it from the first, but the third is reached from the first (on a1, 300 m
// on). The middle fix is dropped as an outlier and the span goes on; with no fix allowed to be
// dropped the trace breaks twice.
TEST(MapMatcher, AFixNoRouteReachesIsDroppedWhenItsNeighboursConnect) {
    constexpr double kDegPerM = 1 / 111194.93;
    graph::RoadGraphBuilder b;
    const auto a1 = straight_road(b, "a1", {0, 0}, {500, 0}, "a", "m");
    const auto a2 = straight_road(b, "a2", {500, 0}, {1000, 0}, "m", "z");
    straight_road(b, "c", {1000, 60}, {0, 60});
    b.add_transition(a1, a2, graph::TurnClass::straight);
    const auto g = std::move(b).build();
    const std::vector<graph::LonLat> fixes = {{100 * kDegPerM, 1 * kDegPerM},
                                              {250 * kDegPerM, 58 * kDegPerM},
                                              {600 * kDegPerM, 1 * kDegPerM}};
    const auto r = MapMatcher(g).match(gps(fixes, {0, 15, 30}));
    EXPECT_EQ(r.breaks, 0u);
    EXPECT_EQ(r.outliers, 1u);
    EXPECT_EQ(r.unmatched, std::vector<std::size_t>{1});
    ASSERT_EQ(r.spans.size(), 1u);
    EXPECT_EQ(r.spans[0].edges, (std::vector<EdgeIndex>{a1, a2}));
    MatchOptions strict;
    strict.max_outliers = 0;
    const auto s = MapMatcher(g, strict).match(gps(fixes, {0, 15, 30}));
    EXPECT_EQ(s.breaks, 2u);
    EXPECT_EQ(s.spans.size(), 3u);
}

// One road east along y = 0 for 3 km. A fix 80 m off it is inside the map but near no road:
// skipped, the span goes on. A fix 2 km off it is beyond the map: the trip is clipped there and
// a new span starts where it comes back, with no break counted.
TEST(MapMatcher, FixesNearNoRoadAreSkippedAndFixesBeyondTheMapClipTheTrip) {
    constexpr double kDegPerM = 1 / 111194.93;
    graph::RoadGraphBuilder b;
    const auto a = straight_road(b, "a", {0, 0}, {3000, 0});
    const auto g = std::move(b).build();
    const MapMatcher matcher(g);
    auto at = [&](double x, double y) { return graph::LonLat{x * kDegPerM, y * kDegPerM}; };
    const auto r = matcher.match(
        gps({at(100, 2), at(400, 80), at(700, 2), at(1500, 2000), at(2300, 2), at(2600, 2)},
            {0, 15, 30, 130, 230, 245}));  // plausible speeds
    EXPECT_EQ(r.breaks, 0u);
    EXPECT_EQ(r.unmatched, std::vector<std::size_t>{1});
    EXPECT_EQ(r.outside, std::vector<std::size_t>{3});
    ASSERT_EQ(r.spans.size(), 2u);
    EXPECT_EQ(r.spans[0].first_point, 0u);
    EXPECT_EQ(r.spans[0].last_point, 2u);
    EXPECT_EQ(r.spans[1].first_point, 4u);
    EXPECT_EQ(r.spans[0].edges, std::vector<EdgeIndex>{a});
}

// The network's area: a square ring road 2 km on a side encloses its middle, 1 km from every
// road; a point 100 m beyond the ring is inside (within one 200 m cell of a road), one 1 km
// beyond it is not.
TEST(CandidateIndex, TheAreaIsTheRoadsNeighbourhoodAndWhatTheyEnclose) {
    constexpr double kDegPerM = 1 / 111194.93;
    graph::RoadGraphBuilder b;
    straight_road(b, "s", {0, 0}, {2000, 0}, "sw", "se");
    straight_road(b, "e", {2000, 0}, {2000, 2000}, "se", "ne");
    straight_road(b, "n", {2000, 2000}, {0, 2000}, "ne", "nw");
    straight_road(b, "w", {0, 2000}, {0, 0}, "nw", "sw");
    const auto g = std::move(b).build();
    const CandidateIndex index(g);
    auto inside = [&](double x, double y) {
        return index.inside_area(index.to_local({x * kDegPerM, y * kDegPerM}));
    };
    EXPECT_TRUE(inside(1000, 1000));
    EXPECT_TRUE(inside(1000, 2100));
    EXPECT_TRUE(inside(-100, 500));
    EXPECT_FALSE(inside(1000, 3000));
    EXPECT_FALSE(inside(-1000, 1000));
    EXPECT_FALSE(inside(5000, 5000));
}

// Hand-computed: road a along y = 0 and road b along y = 6 + x / 10, not connected. Two fixes
// that move 200 m east and 16 m north. On each road the candidates move along one straight
// edge, so the route distance equals the straight distance between the candidates' positions
// and both transitions are exp(0): the posterior is the emissions' alone. Measured between the
// raw fixes (200.64 m apart) instead, the transitions would differ by road (a's candidates are
// 200 m apart, b's 200.6 m) and so would the posterior.
TEST(MapMatcher, TransitionsCompareTheCandidatesPositionsNotTheRawFixes) {
    constexpr double kDegPerM = 1 / 111194.93;
    graph::RoadGraphBuilder b;
    straight_road(b, "a", {0, 0}, {1000, 0});
    straight_road(b, "b", {0, 6}, {1000, 106});
    const auto g = std::move(b).build();
    const MapMatcher matcher(g);  // sigma 10 m
    const graph::XY fixes[] = {{100, 2}, {300, 18}};
    const auto r = matcher.match(gps({{fixes[0].x * kDegPerM, fixes[0].y * kDegPerM},
                                      {fixes[1].x * kDegPerM, fixes[1].y * kDegPerM}}));
    ASSERT_EQ(r.spans.size(), 1u);
    EXPECT_EQ(r.spans[0].edges, std::vector<EdgeIndex>{*g.find_edge("a")});
    // emissions -d^2 / (2 sigma^2), d the distance from the fix to the road's line
    auto emission = [](double d) { return -0.5 * (d / 10) * (d / 10); };
    auto to_b = [](graph::XY p) { return std::abs(0.1 * p.x - p.y + 6) / std::sqrt(1.01); };
    const double on_a = emission(fixes[0].y) + emission(fixes[1].y);
    const double on_b = emission(to_b(fixes[0])) + emission(to_b(fixes[1]));
    const double p_a = 1 / (1 + std::exp(on_b - on_a));  // the same at both points
    EXPECT_NEAR(r.spans[0].confidence, p_a, 1e-6);
}

// A stopped car: its second fix lies 21 m to the side (so it is used: more than min_move from
// the first) and projects 5 m behind the first onto the one-way road a1, which has no way back.
// Within 2 sigma that is the car standing still (route distance 0), not a move backwards that
// only a loop could explain: one span on a1, no break. (Road b1, 2 m from that fix, loses on
// the other two fixes.)
TEST(MapMatcher, AStoppedCarsBackwardScatterIsStandingStill) {
    const auto g = parallel_roads();
    const MapMatcher matcher(g);
    constexpr double kDegPerM = 1 / 111194.93;
    const auto r = matcher.match(gps({{100 * kDegPerM, 1 * kDegPerM},
                                      {95 * kDegPerM, 22 * kDegPerM},
                                      {400 * kDegPerM, 1 * kDegPerM}}));
    EXPECT_EQ(r.breaks, 0u);
    ASSERT_EQ(r.spans.size(), 1u);
    EXPECT_EQ(r.spans[0].edges, std::vector<EdgeIndex>{*g.find_edge("a1")});
    EXPECT_TRUE(r.unmatched.empty());
}

// A U-turn out and back costs its penalty. A dead-end stub: ab east from (0, 0) to (100, 0),
// ba back 3 m north of it, U-turns at both ends. The car drives east on ab; its second fix
// lies nearer ba. Staying on ab: route distance 40 = the candidates' distance, transition
// exp(0). Via the U-turn at b: route 50 + 3 (junction) + 10 + 50 (penalty) = 113 against 40.1 m
// between the candidates, exp(-72.9 / 5); without the penalty exp(-22.9 / 5) = 1 %. The
// emissions differ by under 0.03 in log, so the chosen chain's posterior is above 1 - 1e-5
// only when the penalty is charged.
TEST(MapMatcher, AUTurnOutAndBackPaysItsPenalty) {
    constexpr double kDegPerM = 1 / 111194.93;
    graph::RoadGraphBuilder b;
    const auto ab = straight_road(b, "ab", {0, 0}, {100, 0}, "a", "b");
    const auto ba = straight_road(b, "ba", {100, 3}, {0, 3}, "b", "a");
    b.add_transition(ab, ba, graph::TurnClass::uturn);
    b.add_transition(ba, ab, graph::TurnClass::uturn);
    const auto g = std::move(b).build();
    const MapMatcher matcher(g);
    const auto r =
        matcher.match(gps({{50 * kDegPerM, 0.5 * kDegPerM}, {90 * kDegPerM, 2.5 * kDegPerM}}));
    ASSERT_EQ(r.spans.size(), 1u);
    EXPECT_EQ(r.spans[0].edges, std::vector<EdgeIndex>{ab});
    EXPECT_GT(r.spans[0].confidence, 1 - 1e-5);
}

// Hand-computed: the junction between a1 (0..100 m) and a2 (110..300 m) is 10 m wide, and road
// c runs 8 m north of both, unconnected. Fixes at x = 50 and x = 200, 3 m north. Along a the
// route is 50 + 10 + 90 = 150 m, the candidates' distance, so its transition is exp(0), as is
// c's (one straight edge); the posterior is the emissions' alone: P(a) = 1 / (1 + e^-0.16).
// Leave the junction out and a's route is 140 m: exp(-2), and c would win.
TEST(MapMatcher, RoutesCountTheDistanceAcrossAJunction) {
    constexpr double kDegPerM = 1 / 111194.93;
    graph::RoadGraphBuilder b;
    const auto a1 = straight_road(b, "a1", {0, 0}, {100, 0});
    const auto a2 = straight_road(b, "a2", {110, 0}, {300, 0});
    straight_road(b, "c", {0, 8}, {300, 8});
    b.add_transition(a1, a2, graph::TurnClass::straight);
    const auto g = std::move(b).build();
    const MapMatcher matcher(g);  // sigma 10 m
    const auto r =
        matcher.match(gps({{50 * kDegPerM, 3 * kDegPerM}, {200 * kDegPerM, 3 * kDegPerM}}));
    ASSERT_EQ(r.spans.size(), 1u);
    EXPECT_EQ(r.spans[0].edges, (std::vector<EdgeIndex>{a1, a2}));
    const double on_a = 2 * -0.5 * 0.3 * 0.3, on_c = 2 * -0.5 * 0.5 * 0.5;  // (d / sigma)^2
    EXPECT_NEAR(r.spans[0].confidence, 1 / (1 + std::exp(on_c - on_a)), 1e-6);
}

TEST(MapMatcher, EdgeTimesInterpolateBetweenPointsAtEdgeBoundaries) {
    const auto g = parallel_roads();
    const MapMatcher matcher(g);
    constexpr double kDegPerM = 1 / 111194.93;
    // 100 m at t=0, 900 m at t=80, 1300 m (300 m into a2) at t=120: 10 m/s throughout
    const std::vector<double> times = {0, 80, 120};
    const auto r =
        matcher.match(gps({{100 * kDegPerM, 0}, {900 * kDegPerM, 0}, {1300 * kDegPerM, 0}}, times));
    ASSERT_EQ(r.spans.size(), 1u);
    const auto& span = r.spans[0];
    ASSERT_EQ(span.points.size(), 3u);
    EXPECT_EQ(span.points[2].edge_pos, 1u);
    EXPECT_NEAR(span.points[2].offset_m, 300, 0.5);
    const auto timed = edge_times(
        g, span, gps({{100 * kDegPerM, 0}, {900 * kDegPerM, 0}, {1300 * kDegPerM, 0}}, times));
    ASSERT_EQ(timed.size(), 2u);
    EXPECT_DOUBLE_EQ(timed[0].entry, 0);   // the first point's time
    EXPECT_NEAR(timed[0].exit, 90, 0.05);  // 1000 m reached at 10 m/s from 900 m at 80 s
    EXPECT_NEAR(timed[1].entry, 90, 0.05);
    EXPECT_DOUBLE_EQ(timed[1].exit, 120);  // the last point's time
}

// A road east from lon 0 at lat 0: a1 (200 m) into a mini-roundabout of four 7 m edges
// (r1 north-east, r2 south-east, r3 south-west, r4 north-west), out on a2 (200 m) from its
// eastern corner.
graph::RoadGraph road_through_mini_roundabout() {
    constexpr double kDegPerM = 1 / 111194.93;
    graph::RoadGraphBuilder b;
    auto edge = [&](const std::string& id, graph::XY from, graph::XY to, const std::string& j0,
                    const std::string& j1) {
        graph::EdgeSpec e;
        e.id = id, e.from_junction = j0, e.to_junction = j1;
        e.length_m = std::hypot(to.x - from.x, to.y - from.y);
        e.speed_mps = 10;
        e.shape_xy = {from, to};
        e.shape_lonlat = {{from.x * kDegPerM, from.y * kDegPerM},
                          {to.x * kDegPerM, to.y * kDegPerM}};
        return b.add_edge(e);
    };
    const auto a1 = edge("a1", {0, 0}, {200, 0}, "A", "W");
    const auto r1 = edge("r1", {200, 0}, {205, 5}, "W", "N");
    const auto r2 = edge("r2", {205, 5}, {210, 0}, "N", "E");
    const auto r3 = edge("r3", {210, 0}, {205, -5}, "E", "S");
    const auto r4 = edge("r4", {205, -5}, {200, 0}, "S", "W");
    const auto a2 = edge("a2", {210, 0}, {410, 0}, "E", "B");
    using graph::TurnClass;
    b.add_transition(a1, r1, TurnClass::left);
    b.add_transition(r1, r2, TurnClass::right);
    b.add_transition(r2, r3, TurnClass::right);
    b.add_transition(r3, r4, TurnClass::right);
    b.add_transition(r4, r1, TurnClass::right);
    b.add_transition(r2, a2, TurnClass::left);
    return std::move(b).build();
}

TEST(MapMatcher, AStoppedCarsScatteredFixesBuyNoLapsOfAMiniRoundabout) {
    const auto g = road_through_mini_roundabout();
    const MapMatcher matcher(g);
    constexpr double kDegPerM = 1 / 111194.93;
    const std::vector<EdgeIndex> driven = {*g.find_edge("a1"), *g.find_edge("r1"),
                                           *g.find_edge("r2"), *g.find_edge("a2")};
    for (unsigned seed = 0; seed < 20; ++seed) {
        // 1 Hz, 5 m noise: along a1 at 10 m/s, a minute waiting at the roundabout's entry,
        // then through it and along a2
        std::mt19937 rng(seed);
        std::normal_distribution<double> noise(0, 5);
        std::vector<graph::LonLat> pts;
        std::vector<double> times;
        auto fix = [&](double x, double y) {
            pts.push_back({(x + noise(rng)) * kDegPerM, (y + noise(rng)) * kDegPerM});
            times.push_back(static_cast<double>(times.size()));
        };
        for (double x = 0; x < 198; x += 10) fix(x, 0);
        for (int s = 0; s < 60; ++s) fix(198, 0);
        fix(205, 5);
        for (double x = 210; x <= 400; x += 10) fix(x, 0);
        const auto r = matcher.match(gps(pts, times));
        ASSERT_EQ(r.spans.size(), 1u) << "seed " << seed;
        std::string got;
        for (auto e : r.spans[0].edges) got += g.edge_id(e) + " ";
        EXPECT_EQ(r.spans[0].edges, driven) << "seed " << seed << ": " << got;
    }
}

// The Kubicka tracks (1 Hz, each on its own map) against their true routes, as recorded and
// thinned to one fix every 15 s and every 30 s (a fix kept once 15 / 30 s have passed since the
// last kept): the share of the true route's length matched (recall) and of the matched length
// on the true route (precision). Measured: 0.994 / 0.981 at 1 s, 0.996 / 0.986 at 15 s,
// 0.993 / 0.985 at 30 s (before the sparse-rate matching: 0.992 / 0.985, 0.992 / 0.989,
// 0.989 / 0.989).
class KubickaThinned : public ::testing::TestWithParam<std::tuple<double, double>> {};

TEST_P(KubickaThinned, RecoversTheTrueRoutes) {
    const auto [every_s, least] = GetParam();
    const std::string root = std::string(ROUTEPREF_SHARED_DIR) + "/data/kubicka-mm";
    ROUTEPREF_REQUIRE_SHARED(root);
    double total = 0, matched = 0, matched_all = 0, matched_true = 0;
    for (const auto& dir : std::filesystem::directory_iterator(root)) {
        if (!dir.is_directory()) continue;
        const auto track = read_kubicka(dir.path().string());
        std::vector<graph::GpsPoint> points;
        for (const auto& p : track.points)
            if (points.empty() || p.t - points.back().t >= every_s) points.push_back(p);
        if (points.back().t != track.points.back().t) points.push_back(track.points.back());
        const MapMatcher matcher(track.graph);
        std::unordered_set<std::uint32_t> got;
        for (const auto& span : matcher.match(points).spans)
            for (auto e : span.edges) got.insert(e.value());
        std::unordered_set<std::uint32_t> truth;
        for (auto e : track.route) {
            truth.insert(e.value());
            total += track.graph.length_m(e);
            if (got.count(e.value())) matched += track.graph.length_m(e);
        }
        for (auto e : got) {
            matched_all += track.graph.length_m(EdgeIndex(e));
            if (truth.count(e)) matched_true += track.graph.length_m(EdgeIndex(e));
        }
    }
    ASSERT_GT(total, 0);
    std::cerr << "Kubicka every " << every_s << " s: recall " << matched / total << ", precision "
              << matched_true / matched_all << " (by length)\n";
    EXPECT_GE(matched / total, least);
    EXPECT_GE(matched_true / matched_all, least - 0.01);
}

// the targets: 99 % at 1 Hz, 95 % at 15 s, 90 % at 30 s
INSTANTIATE_TEST_SUITE_P(Rates, KubickaThinned,
                         ::testing::Values(std::tuple{1.0, 0.99}, std::tuple{15.0, 0.95},
                                           std::tuple{30.0, 0.90}));

}  // namespace
}  // namespace routepref::matching
