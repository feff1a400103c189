// Hostile values and files (issue 19): each gets "FILE:LINE: what", a short valid-UTF-8
// message and nothing stored. The expected lines are counted by hand in each input.
#include <gtest/gtest.h>
#include <zlib.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <thread>

#include "importers/diagnostics.hpp"
#include "importers/kubicka.hpp"
#include "importers/network.hpp"
#include "importers/osm_reader.hpp"
#include "importers/sumo_net.hpp"
#include "importers/trace_readers.hpp"
#include "importers/trip_file.hpp"
#include "pipeline/imports.hpp"
#include "pipeline/profile.hpp"
#include "store/database.hpp"

namespace routepref {
namespace {

using importers::ParseError;

std::string temp(const std::string& name) {
    return (std::filesystem::temp_directory_path() / ("routepref_hostile_" + name)).string();
}

std::string write(const std::string& name, const std::string& text) {
    const auto p = temp(name);
    std::ofstream(p, std::ios::binary) << text;
    return p;
}

// The error `f` throws: its message must start with "FILE:LINE: " and contain `what`, be
// valid UTF-8 and stay short whatever the input held.
template <class F>
void expect_error(F&& f, const std::string& file, std::size_t line, const std::string& what) {
    try {
        f();
        ADD_FAILURE() << "expected an error containing: " << what;
    } catch (const std::exception& e) {
        const std::string m = e.what();
        const std::string where = file + (line ? ":" + std::to_string(line) : "") + ": ";
        EXPECT_EQ(m.rfind(where, 0), 0u) << m;
        EXPECT_NE(m.find(what), std::string::npos) << m;
        EXPECT_TRUE(importers::valid_utf8(m)) << m;
        EXPECT_LT(m.size(), file.size() + 600) << m;
    }
}

const std::string kCsv = "id,time,lat,lon,speed\n";

TEST(HostileTraces, CsvNonFiniteAndOutOfRangeValuesNameTheirLine) {
    struct Case {
        std::string row, what;
    } cases[] = {
        {"a,10,nan,-8.6,", "lat 'nan' is not a latitude"},
        {"a,10,41.1,inf,", "lon 'inf' is not a longitude"},
        {"a,inf,41.1,-8.6,", "time 'inf' is neither"},
        {"a,1e308,41.1,-8.6,", "time 1000000"},  // std::to_string(1e308) starts so
        {"a,10,95,-8.6,", "latitude 95.000000 is beyond"},
        {"a,10,41.1,4294967296,", "longitude 4294967296.000000 is beyond"},
        {"a,10,41.1,-8.6,1e308", "speed 1000000"},
        {"a,10,41.1,-8.6,-3", "speed -3.000000 m/s is out of range"},
    };
    for (const auto& c : cases) {
        const auto path = write("values.csv", kCsv + "a,5,41.1,-8.6,\n" + c.row + "\n");
        expect_error([&] { importers::read_csv_traces(path); }, path, 3, c.what);
    }
}

TEST(HostileTraces, CsvRepeatedTimeNamesBothLinesAndSkipBadKeepsTheFirst) {
    const auto path =
        write("repeat.csv", kCsv + "a,5,41.1,-8.6,\nb,5,41.2,-8.6,\na,5,41.1,-8.7,\n");
    expect_error([&] { importers::read_csv_traces(path); }, path, 4,
                 "trace 'a' repeats the time 5.000000 of line 2");
    std::vector<ParseError> skipped;
    const auto traces = importers::read_csv_traces(path, {}, &skipped);
    ASSERT_EQ(traces.size(), 2u);
    ASSERT_EQ(traces[0].points.size(), 1u);
    EXPECT_EQ(traces[0].points[0].lon, -8.6);
    EXPECT_EQ(traces[0].resumed_line, 4u);  // a's rows resume after b's
    EXPECT_EQ(traces[1].resumed_line, 0u);
    ASSERT_EQ(skipped.size(), 1u);
    EXPECT_EQ(skipped[0].line(), 4u);
}

TEST(HostileTraces, CsvIdsMustBeShortUtf8AndBadBytesAreEscaped) {
    const std::string huge(1 << 20, 'x');
    const auto big = write("bigid.csv", kCsv + huge + ",5,41.1,-8.6,\n");
    expect_error([&] { importers::read_csv_traces(big); }, big, 2,
                 "is longer than 256 bytes in row: 'xxx");
    const auto latin1 = write("latin1.csv", kCsv + "caf\xe9,5,41.1,-8.6,\nb,6,41.1,-8.6,\n");
    expect_error([&] { importers::read_csv_traces(latin1); }, latin1, 2,
                 "trace id 'caf\\xe9' is not valid UTF-8");
    // --skip-bad leaves the row out and its message can go into the store's JSON
    std::vector<ParseError> skipped;
    const auto traces = importers::read_csv_traces(latin1, {}, &skipped);
    ASSERT_EQ(traces.size(), 1u);
    ASSERT_EQ(skipped.size(), 1u);
    EXPECT_NO_THROW((void)nlohmann::json(skipped[0].what()).dump());
}

TEST(HostileTraces, CsvByteOrderMarkBeforeTheHeaderIsRead) {
    const auto path = write("bom.csv", "\xEF\xBB\xBF" + kCsv + "a,5,41.1,-8.6,\n");
    const auto traces = importers::read_csv_traces(path);
    ASSERT_EQ(traces.size(), 1u);
    EXPECT_EQ(traces[0].id, "a");
}

std::string gpx(const std::string& points) {
    return "<gpx>\n<trk><name>t</name><trkseg>\n" + points + "</trkseg></trk>\n</gpx>\n";
}
std::string trkpt(const std::string& lat, const std::string& time) {
    return "<trkpt lat=\"" + lat + "\" lon=\"-8.6\"><time>" + time + "</time></trkpt>\n";
}

TEST(HostileTraces, GpxTimesMustIncreaseAndCoordinatesStayOnEarth) {
    const auto back = write("back.gpx", gpx(trkpt("41.1", "20") + trkpt("41.1", "10")));
    expect_error([&] { importers::read_gpx(back); }, back, 4,
                 "time goes back from the time of line 3");
    const auto same = write("same.gpx", gpx(trkpt("41.1", "20") + trkpt("41.2", "20")));
    expect_error([&] { importers::read_gpx(same); }, same, 4, "time repeats the time of line 3");
    const auto huge = write("huge.gpx", gpx(trkpt("41.1", "-1e308")));
    expect_error([&] { importers::read_gpx(huge); }, huge, 3, "s is out of range");
    const auto lat = write("lat.gpx", gpx(trkpt("41.1", "10") + trkpt("95", "20")));
    expect_error([&] { importers::read_gpx(lat); }, lat, 4, "latitude 95.000000 is beyond");
    // with a skip sink the bad point goes, the others stay
    std::vector<ParseError> skipped;
    const auto traces = importers::read_gpx(back, &skipped);
    ASSERT_EQ(traces.size(), 1u);
    EXPECT_EQ(traces[0].points.size(), 1u);
    EXPECT_EQ(skipped.size(), 1u);
}

TEST(HostileTraces, FcdTimestepsMustIncreaseAndAVehicleAppearsOncePerStep) {
    const auto back = write("back.fcd.xml",
                            "<fcd-export>\n<timestep time=\"2\">\n<vehicle id=\"v\" x=\"-8.6\" "
                            "y=\"41.1\"/>\n</timestep>\n<timestep time=\"1\">\n</timestep>\n"
                            "</fcd-export>\n");
    expect_error([&] { importers::read_fcd(back); }, back, 5,
                 "<timestep> time 1.000000 does not follow");
    const auto twice = write("twice.fcd.xml",
                             "<fcd-export>\n<timestep time=\"2\">\n<vehicle id=\"v\" x=\"-8.6\" "
                             "y=\"41.1\"/>\n<vehicle id=\"v\" x=\"-8.6\" y=\"41.2\"/>\n"
                             "</timestep>\n</fcd-export>\n");
    expect_error([&] { importers::read_fcd(twice); }, twice, 4,
                 "vehicle 'v' appears twice in one <timestep>");
    const auto nan = write("nan.fcd.xml",
                           "<fcd-export>\n<timestep time=\"2\">\n<vehicle id=\"v\" x=\"nan\" "
                           "y=\"41.1\"/>\n</timestep>\n</fcd-export>\n");
    expect_error([&] { importers::read_fcd(nan); }, nan, 3, "x='nan' is not a number");
}

TEST(HostileTraces, PortoPolylinePointsStayOnEarth) {
    const auto path =
        write("porto.csv",
              "TRIP_ID,TIMESTAMP,POLYLINE\n1,1372636858,\"[[-8.6,41.1],[4294967296,41.1]]\"\n");
    expect_error([&] { importers::read_porto_csv(path); }, path, 2,
                 "POLYLINE point 1: longitude 4294967296.000000 is beyond");
}

// A gzip file of `mib` MiB of `fill` after `head`: `head`'s own gzip member, then one of
// 1 MiB (about 1 kB), repeated; zlib reads the members as one stream.
std::string filled_gz(const std::string& name, std::size_t mib, char fill,
                      const std::string& head = "") {
    const auto path = temp(name);
    gzFile h = gzopen(path.c_str(), "wb9");  // (an empty member where `head` is empty)
    gzwrite(h, head.data(), static_cast<unsigned>(head.size()));
    gzclose(h);
    const std::string block(1 << 20, fill);
    const auto one = temp(name + ".member");
    gzFile f = gzopen(one.c_str(), "wb9");
    gzwrite(f, block.data(), static_cast<unsigned>(block.size()));
    gzclose(f);
    std::ifstream in(one, std::ios::binary);
    const std::string member((std::istreambuf_iterator<char>(in)),
                             std::istreambuf_iterator<char>());
    std::ofstream out(path, std::ios::binary | std::ios::app);
    for (std::size_t i = 0; i < mib; ++i) out << member;
    return path;
}

TEST(HostileFiles, AGzipBombStopsAtTheCapWithAClearError) {
    // 300 MiB of XML in about 300 kB: past the 256 MiB floor of the cap. The network reader
    // streams it, so without the cap it would read on to the end; zeros it refuses at once
    // as malformed XML.
    const auto bomb = filled_gz("bomb.net.xml.gz", 300, ' ', "<net>");
    const auto compressed = std::filesystem::file_size(bomb);
    ASSERT_LT(compressed, std::size_t{1} << 20);
    EXPECT_EQ(importers::inflate_limit(compressed), importers::kInflateFloor);
    importers::Diagnostics d;
    expect_error([&] { importers::load_network(bomb, {}, d); }, bomb, 0,
                 "inflates past " + std::to_string(importers::kInflateFloor) + " bytes");
    // a file under the cap inflates in full
    const auto small = filled_gz("small.gz", 2, '\0');
    EXPECT_EQ(importers::read_maybe_gzipped(small).size(), std::size_t{2} << 20);
}

std::string osm(const std::string& lon3, const std::string& tags) {
    return "<?xml version=\"1.0\"?>\n<osm version=\"0.6\">\n"
           " <node id=\"1\" lat=\"41.0\" lon=\"-8.0\"/>\n"
           " <node id=\"2\" lat=\"41.001\" lon=\"-8.0\"/>\n"
           " <node id=\"3\" lat=\"41.002\" lon=\"" +
           lon3 +
           "\"/>\n"
           " <way id=\"10\"><nd ref=\"1\"/><nd ref=\"2\"/><nd ref=\"3\"/>"
           "<tag k=\"highway\" v=\"primary\"/>" +
           tags + "</way>\n</osm>\n";
}

TEST(HostileOsm, NanAndHugeTagsFallBackToTheClassDefaultsWithWarnings) {
    importers::Diagnostics plain_d, bad_d;
    const auto plain = importers::read_osm(write("plain.osm", osm("-8.0", "")), {}, plain_d);
    const auto bad =
        importers::read_osm(write("nan.osm", osm("-8.0",
                                                 "<tag k=\"maxspeed\" v=\"nan\"/><tag k=\"lanes\" "
                                                 "v=\"1e10\"/>")),
                            {}, bad_d);
    ASSERT_EQ(bad.num_edges(), plain.num_edges());
    for (std::uint32_t e = 0; e < bad.num_edges(); ++e) {
        const graph::EdgeIndex i{e};
        EXPECT_EQ(bad.speed_mps(i), plain.speed_mps(i));
        EXPECT_EQ(bad.lanes(i), plain.lanes(i));
        EXPECT_TRUE(std::isfinite(bad.travel_time_s(i)));
    }
    EXPECT_EQ(bad_d.warning_count(), plain_d.warning_count() + 2);
    EXPECT_FALSE(importers::parse_maxspeed_kmh("inf"));
    EXPECT_FALSE(importers::parse_maxspeed_kmh("1e308"));
    EXPECT_FALSE(importers::parse_maxspeed_kmh("DE:zone1e9"));
    EXPECT_EQ(importers::parse_maxspeed_kmh("360"), 360.0);
}

TEST(HostileOsm, BadValuesAndMalformedXmlNameTheirLine) {
    importers::Diagnostics d;
    const auto lon = write("badlon.osm", osm("abc", ""));
    expect_error([&] { importers::read_osm(lon, {}, d); }, lon, 5,
                 "coordinate 'abc' is not a plain decimal number");
    // libosmium would read this as latitude 0 (its parser overflows)
    const auto exponent = write("exponent.osm", osm("41e101", ""));
    expect_error([&] { importers::read_osm(exponent, {}, d); }, exponent, 5,
                 "coordinate '41e101' is not a plain decimal number");
    // libosmium's own errors name no line: it is found by the value they quote
    const auto id = write("bigid.osm", osm("-8.0", "<nd ref=\"99999999999999999999999\"/>"));
    expect_error([&] { importers::read_osm(id, {}, d); }, id, 6,
                 "illegal id: '99999999999999999999999'");
    const auto broken = write("broken.osm", "<osm version=\"0.6\">\n<node id=\"1\"\n</osm>\n");
    expect_error([&] { importers::read_osm(broken, {}, d); }, broken, 3, "malformed OSM XML");
}

std::string sumo_net(const std::string& speed, const std::string& connections) {
    return "<net>\n"
           "<edge id=\"a\" from=\"J0\" to=\"J1\" priority=\"1\" type=\"highway.primary\">\n"
           "<lane id=\"a_0\" index=\"0\" speed=\"" +
           speed +
           "\" length=\"100\" shape=\"0,0 100,0\"/>\n</edge>\n"
           "<edge id=\"b\" from=\"J1\" to=\"J2\" priority=\"1\" type=\"highway.primary\">\n"
           "<lane id=\"b_0\" index=\"0\" speed=\"10\" length=\"100\" shape=\"100,0 200,0\"/>\n"
           "</edge>\n" +
           connections + "</net>\n";
}

TEST(HostileSumo, HugeSpeedsSelfConnectionsAndEmptyNetworksAreRefused) {
    importers::Diagnostics d;
    const auto fast = write("fast.net.xml", sumo_net("1e308", ""));
    expect_error([&] { importers::read_sumo_net(fast, {}, d); }, fast, 3,
                 "is faster than any road");
    const auto self =
        write("self.net.xml", sumo_net("10",
                                       "<connection from=\"a\" to=\"a\" fromLane=\"0\" "
                                       "toLane=\"0\" dir=\"t\"/>\n"));
    expect_error([&] { importers::read_sumo_net(self, {}, d); }, self, 8,
                 "connection from edge 'a' to itself");
    auto negative = sumo_net("10", "");
    negative.replace(negative.find("length=\"100\""), 12, "length=\"-5\"");
    const auto neg = write("negative.net.xml", negative);
    expect_error([&] { importers::read_sumo_net(neg, {}, d); }, neg, 3, "negative length");
    // found by fuzz_sumo_net: a priority beyond int's range (its conversion was undefined)
    for (const char* priority : {"1.23e123", "-2000000", "2.5"}) {
        auto text = sumo_net("10", "");
        text.replace(text.find("priority=\"1\""), 12,
                     std::string("priority=\"").append(priority).append("\""));
        const auto bad = write("priority.net.xml", text);
        expect_error([&] { importers::read_sumo_net(bad, {}, d); }, bad, 2,
                     std::string("is not a whole number from -1000000 to 1000000"));
    }
    const auto empty = write("empty.net.xml", "<net>\n</net>\n");
    expect_error([&] { importers::read_sumo_net(empty, {}, d); }, empty, 0,
                 "no edges that vehicle class 'passenger' may use");
    const auto good = write("good.net.xml", sumo_net("10",
                                                     "<connection from=\"a\" to=\"b\" "
                                                     "fromLane=\"0\" toLane=\"0\" "
                                                     "dir=\"s\"/>\n"));
    EXPECT_EQ(importers::read_sumo_net(good, {}, d).num_transitions(), 1u);
}

TEST(HostileProfile, ErrorsNameTheLineOfTheWeight) {
    const auto negative = write("neg.json",
                                "{\"name\": \"a\",\n \"weights\": {\n"
                                "  \"travel_time\": 1.0,\n  \"turn_left\": -2\n}}\n");
    expect_error([&] { pipeline::read_profile(negative); }, negative, 4,
                 "weight of 'turn_left' must be a number from 0 to");
    const auto huge = write("huge.json", "{\"name\": \"a\",\n \"weights\": {\"length\": 1e308}}");
    expect_error([&] { pipeline::read_profile(huge); }, huge, 2, "not 1e+308");
    const auto unknown = write("unknown.json", "{\n\"weights\": {\n\"bogus\": 1}}");
    expect_error([&] { pipeline::read_profile(unknown); }, unknown, 3, "unknown feature 'bogus'");
    const auto comma = write("comma.json", "{\"weights\": {\n\"length\": 1,\n}}");
    expect_error([&] { pipeline::read_profile(comma); }, comma, 3, "not valid JSON");
    const auto latin1 = write("latin1.json", "{\"name\": \"caf\xe9\",\n\"weights\": {}}");
    expect_error([&] { pipeline::read_profile(latin1); }, latin1, 1, "caf\\xe9");
}

// Findings of the fuzz targets, each kept as a regression test.
TEST(FuzzFindings, SumoEdgeDefinedTwiceNamesItsLine) {
    importers::Diagnostics d;
    auto text = sumo_net("10", "");
    text.replace(text.find("<edge id=\"b\""), 12, "<edge id=\"a\"");
    const auto twice = write("twice.net.xml", text);
    expect_error([&] { importers::read_sumo_net(twice, {}, d); }, twice, 5,
                 "edge 'a' is defined twice");
}

TEST(FuzzFindings, AnOsmWayGivenTwiceIsReadOnceWithAWarning) {
    importers::Diagnostics once_d, twice_d;
    const auto once = importers::read_osm(write("once.osm", osm("-8.0", "")), {}, once_d);
    auto text = osm("-8.0", "");
    const auto way = text.substr(text.find(" <way"), text.find("</way>") + 7 - text.find(" <way"));
    text.insert(text.find("</osm>"), way);
    const auto twice = importers::read_osm(write("twice.osm", text), {}, twice_d);
    EXPECT_EQ(twice.num_edges(), once.num_edges());
    EXPECT_EQ(twice_d.warning_count(), once_d.warning_count() + 1);
    EXPECT_NE(twice_d.messages().back().find("way 10 appears twice"), std::string::npos);
}

TEST(FuzzFindings, ProjParameterAndUnknownTripEdgesAreEscaped) {
    importers::Diagnostics d;
    auto text = sumo_net("10", "");
    text.replace(text.find("<edge"), 0,
                 "<location netOffset=\"0,0\" projParameter=\"+proj=nonsense\xc4\"/>\n");
    const auto proj = write("proj.net.xml", text);
    expect_error([&] { importers::read_sumo_net(proj, {}, d); }, proj, 2, "\\xc4");
    const auto cross = importers::read_sumo_net(ROUTEPREF_DATA_DIR "/cross.net.xml", {}, d);
    const auto trips = write("trips.txt", "WC CN\nWC CN\xe6\n");
    expect_error([&] { importers::read_trip_file(trips, cross); }, trips, 2,
                 "unknown edge 'CN\\xe6'");
}

TEST(FuzzFindings, KubickaNumbersMustBeFiniteAndArcsInRangeBeforeAnyCast) {
    const auto dir = temp("kubicka/k");
    std::filesystem::create_directories(dir);
    auto folder = [&](const std::string& nodes, const std::string& arcs) {
        std::ofstream(dir + "/k.nodes") << nodes;
        std::ofstream(dir + "/k.arcs") << arcs;
        std::ofstream(dir + "/k.track") << "13.5 52.4 0\n";
        std::ofstream(dir + "/k.route") << "0\n";
    };
    folder("13.5 52.4\nnan 52.4\n", "0 1\n");
    expect_error([&] { importers::read_kubicka(dir); }, dir + "/k.nodes", 2,
                 "expected 2 numbers, got 'nan 52.4'");
    folder("13.5 52.4\n13.6 52.4\n", "0 1\n1e300 0\n");  // cast first, this was UB
    expect_error([&] { importers::read_kubicka(dir); }, dir + "/k.arcs", 2,
                 "node number out of range");
}

TEST(HostileStore, NonFiniteTimesAreRefusedAndNothingIsStored) {
    const auto path = temp("times.db");
    std::filesystem::remove(path);
    store::Database db(path);
    const auto net = db.network("n", "fp", 2, 1);
    store::TripRow good, bad;
    good.edges = bad.edges = {"a", "b"};
    good.times = {0, 1};
    bad.times = {0, std::numeric_limits<double>::infinity()};
    good.source = bad.source = "test";
    EXPECT_THROW(db.add_trips(net, {good, bad}), store::StoreError);
    EXPECT_TRUE(db.trips("fp").empty());
    db.add_trips(net, {good});
    EXPECT_EQ(db.trips("fp").size(), 1u);
}

TEST(HostileStore, ACorruptFileIsReportedAndLeftAsItWas) {
    std::string junk(8192, '\0');
    for (std::size_t i = 0; i < junk.size(); ++i)
        junk[i] = static_cast<char>((i * 2654435761u) >> 13);
    const auto path = write("junk.db", junk);
    try {
        store::Database db(path);
        ADD_FAILURE() << "expected a StoreError";
    } catch (const store::StoreError& e) {
        EXPECT_NE(std::string(e.what()).find("not a routepref database, or a corrupt one"),
                  std::string::npos)
            << e.what();
    }
    std::ifstream in(path, std::ios::binary);
    const std::string after((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_EQ(after, junk);
    EXPECT_FALSE(std::filesystem::exists(path + "-wal"));
}

TEST(HostileStore, ConnectionsOpeningANewDatabaseAtOnceAllSucceed) {
    // The migration race: each round, four connections create one new database at once.
    for (int round = 0; round < 20; ++round) {
        const auto path = temp("race.db");
        for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(path + suffix);
        std::vector<std::string> errors(4);
        std::vector<std::thread> threads;
        for (int k = 0; k < 4; ++k)
            threads.emplace_back([&, k] {
                try {
                    store::Database db(path);
                    db.network("n" + std::to_string(k), "fp" + std::to_string(k), 1, 0);
                } catch (const std::exception& e) {
                    errors[static_cast<std::size_t>(k)] = e.what();
                }
            });
        for (auto& t : threads) t.join();
        for (const auto& e : errors) EXPECT_EQ(e, "") << "round " << round;
        store::Database db(path);
        EXPECT_EQ(db.schema_version(), store::Database::kSchemaVersion);
        for (int k = 0; k < 4; ++k) EXPECT_EQ(db.trips("fp" + std::to_string(k)).size(), 0u);
    }
}

}  // namespace
}  // namespace routepref

namespace routepref {
namespace {

// The streamed CSV import (fixes straight into the store) against the reader that holds the
// whole file (importers::read_csv_traces, which groups and sorts in memory): the same traces,
// fixes in the same order, the same rows left out.
TEST(StreamedImport, EqualsTheWholeFileReaderOnShuffledInterleavedTraces) {
    std::mt19937 rng(7);
    std::string csv = "id,time,lat,lon,speed\n";
    struct Row {
        int trace, k;
    };
    std::vector<Row> rows;
    for (int trace = 0; trace < 12; ++trace)
        for (int k = 0; k < 40; ++k) rows.push_back({trace, k});
    std::shuffle(rows.begin(), rows.end(), rng);  // interleaved, and out of time order
    for (const auto& r : rows) {
        // every 13th fix of a trace repeats the time of the one before
        const int t = r.k % 13 == 12 ? r.k - 1 : r.k;
        csv += "car" + std::to_string(r.trace) + "," + std::to_string(1000 + t) + "," +
               std::to_string(41.1 + r.k * 1e-4) + "," + std::to_string(-8.6 + r.trace * 1e-3) +
               ",\n";
    }
    const auto path = write("streamed.csv", csv);
    std::vector<ParseError> skipped;
    const auto whole = importers::read_csv_traces(path, {}, &skipped);

    const auto db_path = temp("streamed.db");
    for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(db_path + suffix);
    store::Database db(db_path);
    pipeline::TraceImportSettings settings;
    settings.skip_bad = true;
    const auto report = pipeline::import_trace_files(db, {path}, settings);
    ASSERT_EQ(report.files.size(), 1u);
    EXPECT_EQ(report.files[0].skipped_rows.size(), skipped.size());
    EXPECT_EQ(skipped.size(), 12u * 3);               // k = 12, 25, 38 in every trace
    EXPECT_EQ(report.files[0].warnings.size(), 12u);  // every trace resumes after others
    const auto stored = db.traces();
    ASSERT_EQ(stored.size(), whole.size());
    std::map<std::string, const store::TraceRow*> by_name;
    for (const auto& t : stored) by_name[t.name] = &t;
    for (const auto& t : whole) {
        ASSERT_TRUE(by_name.count(t.id)) << t.id;
        const auto& s = *by_name[t.id];
        EXPECT_EQ(s.line, t.line);
        ASSERT_EQ(s.points.size(), t.points.size()) << t.id;
        for (std::size_t i = 0; i < t.points.size(); ++i) {
            EXPECT_EQ(s.points[i].t, t.points[i].t);
            EXPECT_EQ(s.points[i].lat, t.points[i].lat);
            EXPECT_EQ(s.points[i].lon, t.points[i].lon);
        }
    }
    // without --skip-bad the repeat refuses the file and nothing is stored
    const auto db2_path = temp("streamed2.db");
    for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(db2_path + suffix);
    store::Database db2(db2_path);
    try {
        pipeline::import_trace_files(db2, {path}, {});
        ADD_FAILURE() << "expected a ParseError";
    } catch (const ParseError& e) {
        EXPECT_EQ(std::string(e.what()).rfind(path + ":", 0), 0u) << e.what();
        EXPECT_GT(e.line(), 1u);
        EXPECT_NE(std::string(e.what()).find("repeats the time"), std::string::npos) << e.what();
    }
    EXPECT_TRUE(db2.traces().empty());
}

}  // namespace
}  // namespace routepref
