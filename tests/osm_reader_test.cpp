// The OSM reader, one rule per test, on small hand-written .osm files.
#include "importers/osm_reader.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <osmium/io/any_input.hpp>
#include <osmium/io/any_output.hpp>
#include <sstream>

namespace routepref::importers {
namespace {

using graph::EdgeIndex;
using graph::TurnClass;

// A plus-shaped crossing at node 1 (0,0) with arms to 2 (west), 3 (east), 4 (north), 5 (south),
// about 100 m long, written as OSM XML around Porto. `ways` and `relations` are raw XML.
std::string cross_osm(const std::string& ways, const std::string& relations = "",
                      const std::string& node1_tags = "") {
    std::ostringstream s;
    s.precision(10);
    const double lat0 = 41.15, lon0 = -8.61, d = 0.001;
    struct N {
        int id;
        double dx, dy;
    };
    s << "<?xml version='1.0' encoding='UTF-8'?>\n<osm version=\"0.6\">\n";
    for (const N& n :
         {N{1, 0, 0}, N{2, -1.2, 0}, N{3, 1.2, 0}, N{4, 0, 1}, N{5, 0, -1}, N{6, 2.4, 0}}) {
        s << "  <node id=\"" << n.id << "\" lat=\"" << lat0 + n.dy * d << "\" lon=\""
          << lon0 + n.dx * d << "\"";
        if (n.id == 1 && !node1_tags.empty())
            s << ">" << node1_tags << "</node>\n";
        else
            s << "/>\n";
    }
    s << ways << relations << "</osm>\n";
    return s.str();
}

std::string way(int id, std::initializer_list<int> nodes, const std::string& tags) {
    std::ostringstream s;
    s << "  <way id=\"" << id << "\">";
    for (int n : nodes) s << "<nd ref=\"" << n << "\"/>";
    s << tags << "</way>\n";
    return s.str();
}

std::string tag(const std::string& k, const std::string& v) {
    return "<tag k=\"" + k + "\" v=\"" + v + "\"/>";
}

const std::string kRes = tag("highway", "residential");

// west-east way 10 (2-1-3) and north-south way 20 (4-1-5), both two-way
std::string plus(const std::string& extra_ways = "", const std::string& relations = "",
                 const std::string& we_tags = kRes, const std::string& ns_tags = kRes,
                 const std::string& node1 = "") {
    return cross_osm(way(10, {2, 1, 3}, we_tags) + way(20, {4, 1, 5}, ns_tags) + extra_ways,
                     relations, node1);
}

graph::RoadGraph read(const std::string& xml, Diagnostics* diag = nullptr,
                      const std::string& ext = ".osm") {
    // one file per test and call: ctest runs the tests of this file in parallel processes
    static int counter = 0;
    const auto path =
        (std::filesystem::temp_directory_path() /
         ("routepref_osm_" +
          std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "_" +
          std::to_string(++counter) + ext))
            .string();
    std::ofstream(path) << xml;
    Diagnostics local;
    return read_osm(path, {}, diag ? *diag : local);
}

bool has_move(const graph::RoadGraph& g, const std::string& a, const std::string& b) {
    const auto x = g.find_edge(a), y = g.find_edge(b);
    return x && y && g.find_transition(*x, *y).has_value();
}

TEST(OsmReader, SplitsAtJunctionsAndMakesBothDirections) {
    const auto g = read(plus());
    EXPECT_EQ(g.num_edges(), 8u);  // 4 segments, two directions each
    for (const char* id : {"10#0", "-10#0", "10#1", "-10#1", "20#0", "-20#0", "20#1", "-20#1"})
        EXPECT_TRUE(g.find_edge(id)) << id;
    // 10#0 runs west -> centre: about 0.0012 deg of longitude at 41.15 N
    const double expected = 0.0012 * M_PI / 180 * 6371008.8 * std::cos(41.15 * M_PI / 180);
    EXPECT_NEAR(g.length_m(*g.find_edge("10#0")), expected, 0.01);
    EXPECT_EQ(g.road_class(*g.find_edge("10#0")), graph::RoadClass::residential);
    const auto named = read(plus("", "", kRes + tag("name", "Rua de Santa Catarina")));
    EXPECT_EQ(named.name(*named.find_edge("-10#1")), "Rua de Santa Catarina");
    EXPECT_EQ(named.name(*named.find_edge("20#0")), "");
}

TEST(OsmReader, TurnClassesAndUturnsOnlyAtDeadEnds) {
    const auto g = read(plus());
    const auto t = [&](const char* a, const char* b) {
        return g.turn(*g.find_transition(*g.find_edge(a), *g.find_edge(b)));
    };
    EXPECT_EQ(t("10#0", "10#1"), TurnClass::straight);  // west -> east
    EXPECT_EQ(t("10#0", "-20#0"), TurnClass::left);     // west -> north
    EXPECT_EQ(t("10#0", "20#1"), TurnClass::right);     // west -> south
    EXPECT_FALSE(has_move(g, "10#0", "-10#0"));         // no U-turn at the crossing
    EXPECT_TRUE(has_move(g, "10#1", "-10#1"));          // U-turn at the dead end east
    EXPECT_EQ(t("10#1", "-10#1"), TurnClass::uturn);
    EXPECT_EQ(g.num_transitions(), 4u * 3u + 4u);  // 3 moves per arm in, 4 dead ends
}

TEST(OsmReader, OnewayForwardAndReverse) {
    const auto fwd = read(plus("", "", kRes + tag("oneway", "yes")));
    EXPECT_TRUE(fwd.find_edge("10#0"));
    EXPECT_FALSE(fwd.find_edge("-10#0"));
    const auto rev = read(plus("", "", kRes + tag("oneway", "-1")));
    EXPECT_FALSE(rev.find_edge("10#0"));
    EXPECT_TRUE(rev.find_edge("-10#0"));
    EXPECT_TRUE(rev.find_edge("-10#1"));
    Diagnostics diag;
    const auto rv = read(plus("", "", kRes + tag("oneway", "reversible")), &diag);
    EXPECT_FALSE(rv.find_edge("10#0"));
    EXPECT_EQ(diag.warning_count(), 1u);
}

TEST(OsmReader, RoundaboutImpliesOneway) {
    // a closed roundabout way 30 through nodes 1-3-6-... back to 1 (a triangle with node 4)
    const auto g = read(cross_osm(
        way(30, {1, 3, 4, 1}, tag("highway", "primary") + tag("junction", "roundabout"))));
    EXPECT_EQ(g.num_edges(), 1u);  // one closed way, split only at its own ends
    EXPECT_TRUE(g.find_edge("30#0"));
    EXPECT_FALSE(g.find_edge("-30#0"));
}

// The four arms as separate ways that end at the crossing, as restrictions expect.
std::string split_plus() {
    return way(11, {2, 1}, kRes) + way(12, {1, 3}, kRes) + way(21, {4, 1}, kRes) +
           way(22, {1, 5}, kRes);
}

std::string restriction(int id, int from, int to, const std::string& kind) {
    return "  <relation id=\"" + std::to_string(id) + "\"><member type=\"way\" ref=\"" +
           std::to_string(from) +
           "\" role=\"from\"/><member type=\"node\" ref=\"1\" role=\"via\"/>" +
           "<member type=\"way\" ref=\"" + std::to_string(to) + "\" role=\"to\"/>" +
           tag("type", "restriction") + tag("restriction", kind) + "</relation>\n";
}

TEST(OsmReader, NoLeftTurnRestriction) {
    const auto open = read(cross_osm(split_plus()));
    EXPECT_TRUE(has_move(open, "11#0", "-21#0"));  // west -> north is a left turn
    EXPECT_EQ(open.turn(*open.find_transition(*open.find_edge("11#0"), *open.find_edge("-21#0"))),
              TurnClass::left);
    const auto g = read(cross_osm(split_plus(), restriction(100, 11, 21, "no_left_turn")));
    EXPECT_FALSE(has_move(g, "11#0", "-21#0"));
    EXPECT_TRUE(has_move(g, "11#0", "12#0"));    // straight on stays
    EXPECT_TRUE(has_move(g, "11#0", "22#0"));    // and the right turn
    EXPECT_TRUE(has_move(g, "-12#0", "-21#0"));  // other approaches keep their turns
    EXPECT_EQ(g.num_transitions(), open.num_transitions() - 1);
}

TEST(OsmReader, OnlyStraightOnRestriction) {
    const auto g = read(cross_osm(split_plus(), restriction(101, 11, 12, "only_straight_on")));
    EXPECT_TRUE(has_move(g, "11#0", "12#0"));
    EXPECT_FALSE(has_move(g, "11#0", "-21#0"));
    EXPECT_FALSE(has_move(g, "11#0", "22#0"));
    EXPECT_TRUE(has_move(g, "-12#0", "-21#0"));  // other approaches keep their turns
    EXPECT_TRUE(has_move(g, "21#0", "22#0"));    // north -> south
}

TEST(OsmReader, MaxspeedForms) {
    EXPECT_DOUBLE_EQ(*parse_maxspeed_kmh("50"), 50);
    EXPECT_DOUBLE_EQ(*parse_maxspeed_kmh("50 km/h"), 50);
    EXPECT_NEAR(*parse_maxspeed_kmh("30 mph"), 48.28032, 1e-9);
    EXPECT_NEAR(*parse_maxspeed_kmh("10 knots"), 18.52, 1e-9);
    EXPECT_DOUBLE_EQ(*parse_maxspeed_kmh("PT:urban"), 50);
    EXPECT_DOUBLE_EQ(*parse_maxspeed_kmh("PT:rural"), 90);
    EXPECT_DOUBLE_EQ(*parse_maxspeed_kmh("DE:zone30"), 30);
    EXPECT_DOUBLE_EQ(*parse_maxspeed_kmh("walk"), 5);
    EXPECT_FALSE(parse_maxspeed_kmh("none"));
    EXPECT_FALSE(parse_maxspeed_kmh("signals"));
    const auto g = read(plus("", "", kRes + tag("maxspeed", "30 mph"),
                             tag("highway", "primary") + tag("maxspeed:forward", "PT:urban")));
    EXPECT_NEAR(g.speed_mps(*g.find_edge("10#0")), 48.28032 / 3.6, 1e-9);
    EXPECT_NEAR(g.speed_mps(*g.find_edge("20#0")), 50 / 3.6, 1e-9);
    EXPECT_NEAR(g.speed_mps(*g.find_edge("-20#0")), 27.78, 1e-9);  // primary default backwards
}

TEST(OsmReader, MissingTagsFallBackToClassDefaults) {
    const auto g = read(plus("", "", tag("highway", "primary") + tag("lanes", "3"),
                             tag("highway", "living_street")));
    EXPECT_EQ(g.lanes(*g.find_edge("10#0")), 2);   // 3 lanes two-way: 2 forward
    EXPECT_EQ(g.lanes(*g.find_edge("-10#0")), 1);  // and 1 backward
    EXPECT_EQ(g.lanes(*g.find_edge("20#0")), 1);   // living_street default
    EXPECT_NEAR(g.speed_mps(*g.find_edge("20#0")), 2.78, 1e-12);
    EXPECT_NEAR(g.speed_mps(*g.find_edge("10#0")), 27.78, 1e-12);
    const auto lf = read(
        plus("", "",
             tag("highway", "secondary") + tag("lanes:forward", "3") + tag("lanes:backward", "2")));
    EXPECT_EQ(lf.lanes(*lf.find_edge("10#1")), 3);
    EXPECT_EQ(lf.lanes(*lf.find_edge("-10#1")), 2);
}

TEST(OsmReader, AccessAndNonCarWaysAreDropped) {
    const auto g =
        read(cross_osm(way(10, {2, 1, 3}, kRes + tag("access", "private")) +
                       way(20, {4, 1, 5}, tag("highway", "footway")) +
                       way(30, {1, 6}, kRes + tag("motor_vehicle", "no")) +
                       way(40, {3, 6}, kRes + tag("access", "no") + tag("motorcar", "yes"))));
    EXPECT_EQ(g.num_edges(), 2u);  // only way 40, both directions
    EXPECT_TRUE(g.find_edge("40#0"));
}

TEST(OsmReader, NonCarWaysStillEndEdgesWhereTheyJoin) {
    // a footway and a private driveway join the residential way at node 1 and node 3
    const auto g =
        read(cross_osm(way(10, {2, 1, 3, 6}, kRes) + way(20, {4, 1}, tag("highway", "footway")) +
                       way(30, {3, 5}, tag("highway", "service") + tag("access", "private"))));
    EXPECT_EQ(g.num_edges(), 6u);  // way 10 in three segments, both directions
    EXPECT_TRUE(g.find_edge("10#2"));
    EXPECT_TRUE(has_move(g, "10#0", "10#1"));  // straight through the footway junction
}

TEST(OsmReader, TrafficSignalsOnNodes) {
    const auto g = read(plus("", "", kRes, kRes, tag("highway", "traffic_signals")));
    EXPECT_TRUE(g.traffic_light(*g.find_edge("10#0")));   // ends at the signal
    EXPECT_FALSE(g.traffic_light(*g.find_edge("10#1")));  // starts there
}

TEST(OsmReader, WaysSplitAtTrafficSignals) {
    // one way 2-1-3 with a signal at its middle node 1: two segments, the light on the first
    const auto g = read(cross_osm(way(10, {2, 1, 3}, kRes), "", tag("highway", "traffic_signals")));
    EXPECT_EQ(g.num_edges(), 4u);
    EXPECT_TRUE(g.traffic_light(*g.find_edge("10#0")));
    EXPECT_FALSE(g.traffic_light(*g.find_edge("10#1")));
    EXPECT_TRUE(g.traffic_light(*g.find_edge("-10#1")));  // against the way it ends at node 1
}

TEST(OsmReader, ReadsPbfLikeXml) {
    const std::string xml = plus();
    const auto dir = std::filesystem::temp_directory_path();
    const auto osm = (dir / "routepref_pbf_test.osm").string(),
               pbf = (dir / "routepref_pbf_test.osm.pbf").string();  // this test only
    std::ofstream(osm) << xml;
    std::filesystem::remove(pbf);
    {
        osmium::io::Reader reader(osm);
        osmium::io::Writer writer(pbf);
        while (osmium::memory::Buffer buffer = reader.read()) writer(std::move(buffer));
        writer.close();
        reader.close();
    }
    Diagnostics d1, d2;
    const auto a = read_osm(osm, {}, d1), b = read_osm(pbf, {}, d2);
    ASSERT_EQ(a.num_edges(), b.num_edges());
    ASSERT_EQ(a.num_transitions(), b.num_transitions());
    for (std::uint32_t e = 0; e < a.num_edges(); ++e) {
        EXPECT_EQ(a.edge_id(EdgeIndex(e)), b.edge_id(EdgeIndex(e)));
        EXPECT_NEAR(a.length_m(EdgeIndex(e)), b.length_m(EdgeIndex(e)), 1e-6);  // pbf: 1e-7 deg
    }
}

TEST(OsmReader, MalformedFileFails) {
    EXPECT_THROW(read("<osm version=\"0.6\"><node id=\"1\" lat=\"x\""), ParseError);
}

}  // namespace
}  // namespace routepref::importers
