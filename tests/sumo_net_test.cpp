#include "importers/sumo_net.hpp"

#include <gtest/gtest.h>
#include <zlib.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

#include "graph/features.hpp"
#include "graph/shortest_path.hpp"
#include "same_graph.hpp"

namespace routepref::importers {
namespace {

using graph::RoadClass;
using graph::TurnClass;

const std::string kData = ROUTEPREF_DATA_DIR;
const std::string kSumoTools = "/usr/share/sumo/tools";

graph::RoadGraph read(const std::string& path, Diagnostics* diag = nullptr) {
    Diagnostics local;
    return read_sumo_net(path, {}, diag ? *diag : local);
}

std::string write_temp(const std::string& name, const std::string& text) {
    // named after the test: ctest runs the tests of this file in parallel processes
    const auto path =
        std::filesystem::temp_directory_path() /
        ("routepref_" +
         std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "_" + name);
    std::ofstream(path) << text;
    return path.string();
}

std::string slurp(const std::string& path) {
    std::ifstream in(path);
    return {std::istreambuf_iterator<char>(in), {}};
}

TEST(SumoNet, HandWrittenCrossEveryEdge) {
    Diagnostics diag;
    const auto g = read(kData + "/cross.net.xml", &diag);
    // car edges: all normal edges but the bus-only CB and the footway CF
    ASSERT_EQ(g.num_edges(), 9u);
    EXPECT_FALSE(g.find_edge(":C_0"));
    EXPECT_FALSE(g.find_edge("CB"));
    EXPECT_FALSE(g.find_edge("CF"));
    struct Expected {
        const char* id;
        const char* from;
        const char* to;
        double length, speed;
        int lanes;
        RoadClass cls;
        int priority;
        bool light;
    };
    const Expected expected[] = {
        {"WC", "W", "C", 95, 13.89, 1, RoadClass::primary, 12, true},  // bus lane not counted
        {"CW", "C", "W", 95, 13.89, 1, RoadClass::primary, 12, false},
        {"EC", "E", "C", 95, 8.33, 1, RoadClass::residential, 7, true},
        {"CE", "C", "E", 95, 8.33, 1, RoadClass::residential, 7, false},  // _link folded
        {"NC", "N", "C", 95, 11.11, 1, RoadClass::tertiary, 9, true},
        {"CN", "C", "N", 95, 16.67, 2, RoadClass::tertiary, 9, false},  // fastest lane
        {"SC", "S", "C", 95, 11.11, 1, RoadClass::tertiary, 9, true},
        {"CS", "C", "S", 95, 13.89, 1, RoadClass::other, 0, false},  // defaults
        {"CNE", "C", "NE", 134.4, 5.56, 1, RoadClass::service, 5, false},
    };
    for (const auto& x : expected) {
        SCOPED_TRACE(x.id);
        const auto e = g.find_edge(x.id);
        ASSERT_TRUE(e);
        EXPECT_EQ(g.junction_id(g.from_junction(*e)), x.from);
        EXPECT_EQ(g.junction_id(g.to_junction(*e)), x.to);
        EXPECT_DOUBLE_EQ(g.length_m(*e), x.length);
        EXPECT_DOUBLE_EQ(g.speed_mps(*e), x.speed);
        EXPECT_EQ(g.lanes(*e), x.lanes);
        EXPECT_EQ(g.road_class(*e), x.cls);
        EXPECT_EQ(g.priority(*e), x.priority);
        EXPECT_EQ(g.traffic_light(*e), x.light);
    }
    EXPECT_EQ(g.name(*g.find_edge("WC")), "Westweg");
    EXPECT_EQ(g.name(*g.find_edge("CW")), "");
    // CE has an edge shape (the road's centre line), but the lane's shape is the one kept:
    // it is where vehicles drive, and it tells a direction from its opposite
    const auto ce = g.shape_xy(*g.find_edge("CE"));
    ASSERT_EQ(ce.size(), 2u);
    EXPECT_DOUBLE_EQ(ce[0].x, 5.0);
    EXPECT_DOUBLE_EQ(ce[0].y, -1.6);
    // CS: no type, no priority, no speed: three warnings, each naming the edge
    EXPECT_EQ(diag.warning_count(), 3u);
    for (const auto& m : diag.messages()) EXPECT_NE(m.find("'CS'"), std::string::npos) << m;
}

TEST(SumoNet, HandWrittenCrossEveryTransition) {
    const auto g = read(kData + "/cross.net.xml");
    const std::tuple<const char*, const char*, TurnClass> expected[] = {
        {"WC", "CE", TurnClass::straight}, {"WC", "CN", TurnClass::left},
        {"WC", "CS", TurnClass::right},    {"WC", "CW", TurnClass::uturn},
        {"WC", "CNE", TurnClass::left},   // dir L: partially left
        {"SC", "CNE", TurnClass::right},  // dir R: partially right
        {"SC", "CN", TurnClass::straight}, {"EC", "CW", TurnClass::straight},
        {"NC", "CS", TurnClass::straight}, {"NC", "CE", TurnClass::left},
    };
    // two lane connections WC->CE (bus lane and car lane) make one transition; connections
    // to CB and CF (no car lane) and from the internal edge make none
    ASSERT_EQ(g.num_transitions(), std::size(expected));
    for (const auto& [from, to, turn] : expected) {
        SCOPED_TRACE(std::string(from) + "->" + to);
        const auto t = g.find_transition(*g.find_edge(from), *g.find_edge(to));
        ASSERT_TRUE(t);
        EXPECT_EQ(g.turn(*t), turn);
    }
    const auto left = g.find_transition(*g.find_edge("WC"), *g.find_edge("CN"));
    EXPECT_NEAR(g.turn_angle_deg(*left), 90.0, 1e-9);
    const auto half_right = g.find_transition(*g.find_edge("SC"), *g.find_edge("CNE"));
    EXPECT_NEAR(g.turn_angle_deg(*half_right), -45.0, 1e-9);
}

TEST(SumoNet, LonLatThroughTheLocation) {
    const auto g = read(kData + "/cross.net.xml");
    ASSERT_TRUE(g.geo_referenced());
    // net (x, y) = UTM 33 (500000 + x, y). On the central meridian (15 E) the easting offset
    // is zero; near the equator 1 m of northing is 1 / (0.9996 * 110574.27) degrees of
    // latitude and 1 m of easting 1 / (0.9996 * 111319.49) degrees of longitude.
    const auto ce = g.shape_lonlat(*g.find_edge("CE"));  // lane CE_0: (5,-1.6) -> (100,-1.6)
    EXPECT_NEAR(ce[0].lon, 15.0 + 5 / (0.9996 * 111319.49), 1e-9);
    EXPECT_NEAR(ce[0].lat, -1.6 / (0.9996 * 110574.27), 1e-9);
    EXPECT_NEAR(ce[1].lon, 15.0 + 100 / (0.9996 * 111319.49), 1e-7);
    const auto cn = g.shape_lonlat(*g.find_edge("CN"));  // (1.6,5) -> (1.6,100)
    EXPECT_NEAR(cn[1].lat, 100 / (0.9996 * 110574.27), 1e-7);
}

// The edge locator is the linear scan made fast: on SUMO's DRT network, 3000 random points in
// and around its box and far from it snap to the same edge at the same distance, to the bit;
// with a distance limit, exactly the snaps farther than the limit are refused.
TEST(EdgeLocator, EqualsTheLinearScanToTheBit) {
    const auto g = read(kSumoTools + "/game/DRT/osm.net.xml");
    const graph::EdgeLocator locator(g);
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> lon(13.49, 13.57), lat(52.41, 52.45), far(-50, 50);
    std::size_t refused = 0;
    for (int i = 0; i < 3000; ++i) {
        const graph::LonLat p = i % 10 == 9 ? graph::LonLat{13.5 + far(rng), 52.4 + far(rng) / 2}
                                            : graph::LonLat{lon(rng), lat(rng)};
        const auto want = graph::nearest_edge(g, p);
        const auto got = locator.nearest(p);
        ASSERT_TRUE(want && got);
        EXPECT_EQ(got->edge, want->edge) << p.lon << "," << p.lat;
        EXPECT_EQ(got->distance_m, want->distance_m) << p.lon << "," << p.lat;
        const auto within = locator.nearest(p, 300);
        EXPECT_EQ(within.has_value(), want->distance_m <= 300) << p.lon << "," << p.lat;
        if (within) {
            EXPECT_EQ(within->edge, want->edge);
        }
        refused += !within;
    }
    EXPECT_GT(refused, 300u);  // the far points, and some in the box's empty corners
}

TEST(SumoNet, ReadsGzippedNetworks) {
    const std::string text = slurp(kData + "/cross.net.xml");
    const auto path = std::filesystem::temp_directory_path() / "routepref_test_cross.net.xml.gz";
    gzFile f = gzopen(path.c_str(), "wb");
    ASSERT_TRUE(f);
    gzwrite(f, text.data(), static_cast<unsigned>(text.size()));
    gzclose(f);
    const auto g = read(path.string());
    EXPECT_EQ(g.num_edges(), 9u);
    EXPECT_EQ(g.num_transitions(), 10u);
}

// Malformed inputs fail with file and line.
void expect_error_at(const std::string& text, std::size_t line, const std::string& needle) {
    const auto path = write_temp("bad.net.xml", text);
    try {
        read(path);
        FAIL() << "expected a ParseError";
    } catch (const ParseError& e) {
        EXPECT_EQ(e.line(), line) << e.what();
        EXPECT_NE(std::string(e.what()).find(path + ":" + std::to_string(line) + ":"),
                  std::string::npos)
            << e.what();
        EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
}

std::string replace_once(std::string s, const std::string& from, const std::string& to) {
    const auto at = s.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return s.replace(at, from.size(), to);
}

std::size_t line_of(const std::string& text, const std::string& needle) {
    const auto at = text.find(needle);
    return static_cast<std::size_t>(std::count(text.begin(), text.begin() + at, '\n')) + 1;
}

TEST(SumoNet, MalformedNonNumericLength) {
    const std::string good = slurp(kData + "/cross.net.xml");
    const std::string bad = replace_once(good, R"(id="EC_0" index="0" speed="8.33" length="95.00")",
                                         R"(id="EC_0" index="0" speed="8.33" length="9five")");
    expect_error_at(bad, line_of(bad, "9five"), "length='9five' is not a number");
}

TEST(SumoNet, MalformedConnectionToUnknownEdge) {
    const std::string good = slurp(kData + "/cross.net.xml");
    const std::string bad = replace_once(good, R"(from="NC" to="CE")", R"(from="NC" to="XX")");
    expect_error_at(bad, line_of(bad, "to=\"XX\""), "unknown edge 'XX'");
}

TEST(SumoNet, MalformedTruncatedXml) {
    const std::string good = slurp(kData + "/cross.net.xml");
    const std::string bad = good.substr(0, good.find("<junction id=\"C\""));
    const std::size_t last_line =
        static_cast<std::size_t>(std::count(bad.begin(), bad.end(), '\n')) + 1;
    expect_error_at(bad, last_line, "malformed XML");
}

// The reader streams the file, and SUMO writes the location, the edges, the junctions, then
// the connections; the edges need the junctions and the location, and the connections the
// edges. In any other order the network is the same: here the connections first, the
// junctions next, the edges (in their order) and the location last.
TEST(SumoNet, TheElementsInAnyOrderGiveTheSameNetwork) {
    const std::string good = slurp(kData + "/cross.net.xml");
    std::istringstream lines(good);
    std::string head, location, edges, junctions, connections, line, *to = &head;
    while (std::getline(lines, line)) {
        if (line.find("<location") != std::string::npos) {
            location = line + "\n";
            to = &edges;
            continue;
        }
        if (line.find("<junction") != std::string::npos) to = &junctions;
        if (line.find("<connection") != std::string::npos) to = &connections;
        if (line.find("</net>") != std::string::npos) break;
        *to += line + "\n";
    }
    ASSERT_FALSE(location.empty() || edges.empty() || junctions.empty() || connections.empty());
    Diagnostics good_diag, mixed_diag;
    const auto want = read(kData + "/cross.net.xml", &good_diag);
    const auto mixed =
        write_temp("mixed.net.xml", head + connections + junctions + edges + location + "</net>\n");
    expect_same_graph(read(mixed, &mixed_diag), want);
    EXPECT_EQ(mixed_diag.warning_count(), good_diag.warning_count());
    EXPECT_TRUE(want.traffic_light(*want.find_edge("WC")));  // the oracle has what is checked
    EXPECT_TRUE(want.geo_referenced());
    // a connection to an edge the file never defines still names its own line
    const std::string bad_connection =
        R"(    <connection from="NC" to="XX" fromLane="0" toLane="0" dir="s"/>)";
    const std::string bad =
        head + connections + bad_connection + "\n" + junctions + edges + location + "</net>\n";
    expect_error_at(bad, line_of(bad, "to=\"XX\""), "connection to unknown edge 'XX'");
}

TEST(SumoNet, MissingFileIsAnError) { EXPECT_THROW(read("/nonexistent/net.net.xml"), ParseError); }

// The oracle: SUMO's own sumolib, run by Debian's python3.
nlohmann::json sumolib_counts(const std::string& net) {
    const std::string cmd = "SUMO_HOME=/usr/share/sumo /usr/bin/python3 " +
                            std::string(ROUTEPREF_SOURCE_DIR) + "/tests/sumolib_counts.py " + net;
    std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(cmd.c_str(), "r"), pclose);
    std::string out;
    std::array<char, 256> buf{};
    while (pipe && fgets(buf.data(), buf.size(), pipe.get())) out += buf.data();
    return nlohmann::json::parse(out);
}

class SumoShippedNetwork : public ::testing::TestWithParam<std::string> {};

TEST_P(SumoShippedNetwork, CountsEqualSumolib) {
    const std::string net = kSumoTools + "/" + GetParam();
    ASSERT_TRUE(std::filesystem::exists(net)) << net << " missing: run scripts/setup.sh";
    const auto oracle = sumolib_counts(net);
    const auto g = read(net);
    EXPECT_EQ(g.num_edges(), oracle["edges"].get<std::size_t>());
    EXPECT_EQ(g.num_transitions(), oracle["transitions"].get<std::size_t>());
    EXPECT_TRUE(g.geo_referenced());
}

INSTANTIATE_TEST_SUITE_P(Shipped, SumoShippedNetwork,
                         ::testing::Values("game/DRT/osm.net.xml", "game/A10KW/osm.net.xml"));

}  // namespace
}  // namespace routepref::importers
