#include "importers/trip_file.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "importers/sumo_net.hpp"

namespace routepref::importers {
namespace {

const std::string kData = ROUTEPREF_DATA_DIR;
const std::string kFixtures = std::string(ROUTEPREF_SOURCE_DIR) + "/tests/fixtures";

graph::RoadGraph cross() {
    Diagnostics d;
    return read_sumo_net(kData + "/cross.net.xml", {}, d);
}

std::vector<std::string> ids(const graph::RoadGraph& g, const EdgeSequence& s) {
    std::vector<std::string> out;
    for (auto e : s.edges) out.push_back(g.edge_id(e));
    return out;
}

TEST(TripFile, ReadsEdgeLines) {
    const auto g = cross();
    const auto trips = read_trip_file(kFixtures + "/cross_trips.txt", g);
    ASSERT_EQ(trips.size(), 3u);
    EXPECT_EQ(ids(g, trips[0]), (std::vector<std::string>{"WC", "CN"}));
    EXPECT_EQ(ids(g, trips[1]), (std::vector<std::string>{"WC", "CS"}));  // comma separated
    EXPECT_EQ(trips[0].line, 2u);                                         // after the comment line
}

TEST(TripFile, HashInsideAnEdgeIdIsNoComment) {
    const std::string drt = "/usr/share/sumo/tools/game/DRT/osm.net.xml";
    ASSERT_TRUE(std::filesystem::exists(drt)) << "run scripts/setup.sh";
    Diagnostics d;
    const auto g = read_sumo_net(drt, {}, d);
    const auto path = std::filesystem::temp_directory_path() / "routepref_trip_hash.txt";
    std::ofstream(path) << "# a comment line\n314415495#4 314415495#5 # the rest is a comment\n"
                           "314415495#5,314415495#6#not-a-comment-start\n";
    EXPECT_THROW(read_trip_file(path.string(), g), ParseError);  // "314415495#6#not-..." unknown
    std::ofstream(path) << "# a comment line\n314415495#4 314415495#5 # the rest is a comment\n";
    const auto trips = read_trip_file(path.string(), g);
    ASSERT_EQ(trips.size(), 1u);
    EXPECT_EQ(ids(g, trips[0]), (std::vector<std::string>{"314415495#4", "314415495#5"}));
}

TEST(TripFile, ReadsSumoRouteFiles) {
    const auto g = cross();
    const auto trips = read_trip_file(kFixtures + "/cross_routes.rou.xml", g);
    ASSERT_EQ(trips.size(), 3u);
    EXPECT_EQ(ids(g, trips[2]), (std::vector<std::string>{"NC", "CE"}));
    EXPECT_EQ(trips[1].line, 7u);
}

void expect_error(const std::string& text, const std::string& needle) {
    const auto path = (std::filesystem::temp_directory_path() / "routepref_bad_trips.txt").string();
    std::ofstream(path) << text;
    try {
        read_trip_file(path, cross());
        FAIL() << "expected a ParseError";
    } catch (const ParseError& e) {
        EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
}

TEST(TripFile, BadTripsNameFileAndLine) {
    expect_error("WC CN\nWC XX\n", "routepref_bad_trips.txt:2: unknown edge 'XX'");
    expect_error("WC CN\n\nCE CN\n", ":3: no transition from 'CE' to 'CN'");
    expect_error("<routes>\n<vehicle id=\"a\">\n<route edges=\"WC CB\"/>\n</vehicle>\n</routes>\n",
                 ":3: unknown edge 'CB'");
    expect_error("<routes>\n<vehicle id=\"a\">\n<route edges=\"WC CN\"/>\n</vehicle>\n",
                 ":4: malformed XML");
}

// A MaxEnt trip ends on its first arrival: a line that reaches its last edge earlier is refused.
// The loop is found by a breadth-first search over the network's transitions.
TEST(TripFile, ATripThatPassesItsDestinationEarlierIsRefused) {
    Diagnostics d;
    const auto g = read_sumo_net("/usr/share/sumo/tools/game/DRT/osm.net.xml", {}, d);
    std::vector<std::string> loop;
    for (std::uint32_t start = 0; start < g.num_edges() && loop.empty(); ++start) {
        std::vector<std::uint32_t> parent(g.num_edges(), graph::EdgeIndex::kInvalid);
        std::vector<std::uint32_t> queue = {start};
        for (std::size_t q = 0; q < queue.size() && loop.empty(); ++q) {
            const auto e = queue[q];
            for (auto t = g.first_out()[e]; t < g.first_out()[e + 1]; ++t) {
                const auto a = g.transition_targets()[t];
                if (a == start) {  // back at the start: start ... e start
                    for (auto x = e; x != start; x = parent[x])
                        loop.push_back(g.edge_id(graph::EdgeIndex(x)));
                    loop.push_back(g.edge_id(graph::EdgeIndex(start)));
                    std::reverse(loop.begin(), loop.end());
                    loop.push_back(g.edge_id(graph::EdgeIndex(start)));
                    break;
                }
                if (parent[a] == graph::EdgeIndex::kInvalid && a != start)
                    parent[a] = e, queue.push_back(a);
            }
        }
    }
    ASSERT_GE(loop.size(), 3u);
    const auto path = (std::filesystem::temp_directory_path() / "routepref_loop_trip.txt").string();
    {
        std::ofstream out(path);
        for (const auto& id : loop) out << id << " ";
        out << "\n";
    }
    try {
        read_trip_file(path, g);
        FAIL() << "a trip through its destination was read";
    } catch (const ParseError& e) {
        EXPECT_NE(
            std::string(e.what()).find(":1: the trip passes its destination edge before the end"),
            std::string::npos)
            << e.what();
    }
}

}  // namespace
}  // namespace routepref::importers
