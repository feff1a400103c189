// The saved graph (.rpgraph) against the importers that made it: read back, it is the graph
// the SUMO or OSM reader gave, field for field; a file that is not whole or not one is refused
// with its name, the byte and what is wrong.
#include "importers/graph_file.hpp"

#include <gtest/gtest.h>
#include <zlib.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "drt_profile.hpp"
#include "graph/fingerprint.hpp"
#include "importers/network.hpp"
#include "same_graph.hpp"
#include "shared_data.hpp"

namespace routepref::importers {
namespace {

using routepref::testing::kDrtNet;
const std::string kData = ROUTEPREF_DATA_DIR;

// named after the test: ctest runs the tests of this file in parallel processes
std::string temp_path(const std::string& name) {
    return (std::filesystem::temp_directory_path() /
            ("routepref_" +
             std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "_" +
             name))
        .string();
}

std::string slurp(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), {}};
}

void spill(const std::string& path, const std::string& bytes) {
    std::ofstream(path, std::ios::binary)
        .write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

graph::RoadGraph import(const std::string& path) {
    Diagnostics diag;
    return load_network(path, {}, diag);
}

// A saved copy of `g` read back is `g`, field for field, with its fingerprint.
void expect_round_trip(const graph::RoadGraph& g, const std::string& name) {
    const auto path = temp_path(name + ".rpgraph");
    write_graph_file(g, "passenger", path);
    EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
    const auto back = import(path);  // through the entry point every command uses
    expect_same_graph(back, g);
    EXPECT_EQ(back.num_junctions(), g.num_junctions());
    EXPECT_EQ(graph::fingerprint(back), graph::fingerprint(g));
    std::filesystem::remove(path);
}

TEST(GraphFile, SumoNetworksComeBackFieldForField) {
    const auto cross = import(kData + "/cross.net.xml");
    ASSERT_TRUE(cross.geo_referenced());
    ASSERT_TRUE(cross.traffic_light(*cross.find_edge("WC")));  // the oracle has what is checked
    expect_round_trip(cross, "cross");
    ASSERT_TRUE(std::filesystem::exists(kDrtNet)) << kDrtNet << " missing: run scripts/setup.sh";
    const auto drt = import(kDrtNet);
    bool named = false, many_lanes = false;
    for (std::uint32_t e = 0; e < drt.num_edges(); ++e) {
        named = named || !drt.name(graph::EdgeIndex(e)).empty();
        many_lanes = many_lanes || drt.lanes(graph::EdgeIndex(e)) > 1;
    }
    ASSERT_TRUE(named && many_lanes);
    expect_round_trip(drt, "drt");
}

TEST(GraphFile, PortoOsmComesBackFieldForField) {
    const std::string porto = std::string(ROUTEPREF_SHARED_DIR) + "/data/porto/porto_drive.osm.pbf";
    ROUTEPREF_REQUIRE_SHARED(porto);
    expect_round_trip(import(porto), "porto");
}

// Not geo-referenced, with what the importers above may not have: a name in another script, an
// empty one, a shape of one point, every turn class, angles given.
TEST(GraphFile, AHandMadeGraphComesBack) {
    graph::RoadGraphBuilder b;
    auto edge = [&](std::string id, std::string name, std::vector<graph::XY> shape) {
        graph::EdgeSpec s;
        s.id = std::move(id), s.name = std::move(name);
        s.from_junction = "j" + s.id, s.to_junction = "k" + s.id;
        s.length_m = 12.25, s.speed_mps = 13.9, s.lanes = 3, s.priority = -2;
        s.road_class = graph::RoadClass::living_street, s.traffic_light = true;
        s.shape_xy = std::move(shape);
        return b.add_edge(std::move(s));
    };
    const auto a = edge("a", "Rua de Santa Catarina", {{0, 0}, {10, 0}});
    const auto c = edge("c", "улица", {{10, 0}});
    const auto d = edge("d", "", {{10, 0}, {10, 10}, {20, 10}});
    b.add_transition(a, c, graph::TurnClass::straight, 0.5);
    b.add_transition(a, d, graph::TurnClass::left, -90.25);
    b.add_transition(c, d, graph::TurnClass::right, 1e-300);
    b.add_transition(d, a, graph::TurnClass::uturn);
    const auto g = std::move(b).build();
    ASSERT_FALSE(g.geo_referenced());
    expect_round_trip(g, "hand");
}

class BadGraphFile : public ::testing::Test {
  protected:
    void SetUp() override {
        write_graph_file(import(kData + "/cross.net.xml"), "passenger", good_path);
        good = slurp(good_path);
    }
    void TearDown() override {
        std::filesystem::remove(good_path);
        std::filesystem::remove(bad_path);
    }
    // `bytes` with a CRC-32 made for them: a file that is whole, but wrong inside
    static std::string resealed(std::string bytes) {
        bytes.resize(bytes.size() - 4);
        const auto crc = static_cast<std::uint32_t>(crc32(
            0, reinterpret_cast<const Bytef*>(bytes.data()), static_cast<uInt>(bytes.size())));
        bytes.append(reinterpret_cast<const char*>(&crc), 4);
        return bytes;
    }
    // reading `bytes` throws a ParseError naming the file and saying `what`
    void expect_refused(const std::string& bytes, const std::string& what,
                        const std::string& vclass = "passenger") {
        spill(bad_path, bytes);
        try {
            read_graph_file(bad_path, vclass);
            ADD_FAILURE() << "read without an error; wanted: " << what;
        } catch (const ParseError& e) {
            EXPECT_EQ(e.file(), bad_path);
            EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
        }
    }
    std::string good_path = temp_path("good.rpgraph"), bad_path = temp_path("bad.rpgraph");
    std::string good;
};

TEST_F(BadGraphFile, AnotherFileIsNotOne) {
    expect_refused(slurp(kData + "/cross.net.xml"), "not a routepref graph file");
    expect_refused("", "not a routepref graph file");
}

TEST_F(BadGraphFile, EveryTruncationIsRefused) {
    for (std::size_t keep = 0; keep < good.size(); keep += 1 + keep / 7)
        expect_refused(good.substr(0, keep), keep < 8 ? "not a routepref graph file" : "truncated");
}

TEST_F(BadGraphFile, AnyChangedByteIsRefused) {
    for (std::size_t at = 8; at < good.size(); at += 97) {
        std::string bad = good;
        bad[at] = static_cast<char>(bad[at] ^ 0x10);
        expect_refused(bad, "its CRC-32 does not match");
    }
}

TEST_F(BadGraphFile, AnotherVehicleClassIsRefused) {
    expect_refused(good, "saved for vehicle class 'passenger', asked for 'bus'", "bus");
}

TEST_F(BadGraphFile, WholeButWrongInsideIsRefused) {
    std::string v2 = good;
    v2[8] = 2;  // the version after the magic
    expect_refused(resealed(v2), "at byte 12: format version 2, this routepref reads version 1");
    // the edge count, after the magic, version, vclass "passenger" and the geo flag
    const std::size_t edges_at = 8 + 4 + 4 + 9 + 1;
    std::uint64_t edges;
    std::memcpy(&edges, good.data() + edges_at, 8);
    ASSERT_EQ(edges, import(kData + "/cross.net.xml").num_edges());
    std::string many = good;
    const std::uint64_t huge = 1ull << 40;
    std::memcpy(many.data() + edges_at, &huge, 8);
    expect_refused(resealed(many), "the edge count: more than the file holds");
    // the last transition's target (before its turn, angle and the CRC) past the edges
    std::string far = good;
    const auto past = static_cast<std::uint32_t>(edges);
    std::memcpy(far.data() + far.size() - 4 - 8 - 1 - 4, &past, 4);
    expect_refused(resealed(far), "a transition names an edge the file has not");
    std::string turn = good;
    turn[turn.size() - 4 - 8 - 1] = 4;
    expect_refused(resealed(turn), "turn class 4");
    std::string longer = good;
    longer.insert(longer.size() - 4, "x");
    expect_refused(resealed(longer), "bytes after the last transition");
}

TEST_F(BadGraphFile, AFailedWriteLeavesTheOldFile) {
    const auto cross = import(kData + "/cross.net.xml");
    EXPECT_THROW(write_graph_file(cross, "passenger", "/nonexistent/dir/x.rpgraph"),
                 std::runtime_error);
    // a directory where the temporary file would go: the old file stays whole
    std::filesystem::create_directory(good_path + ".tmp");
    EXPECT_THROW(write_graph_file(graph::RoadGraph{}, "passenger", good_path), std::exception);
    std::filesystem::remove(good_path + ".tmp");
    EXPECT_EQ(slurp(good_path), good);
}

}  // namespace
}  // namespace routepref::importers
