#include <gtest/gtest.h>
#include <sqlite3.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <stdexcept>

#include "store/database.hpp"

namespace routepref::store {
namespace {

std::string fresh_db(const std::string& name) {
    const auto p = std::filesystem::temp_directory_path() / ("routepref_store_" + name + ".db");
    for (const char* ext : {"", "-wal", "-shm"}) std::filesystem::remove(p.string() + ext);
    return p.string();
}

TEST(Store, CreatesTheCurrentSchema) {
    Database db(fresh_db("schema"));
    EXPECT_EQ(db.schema_version(), Database::kSchemaVersion);
    EXPECT_TRUE(db.models().empty());
}

TEST(Store, RefusesANewerSchema) {
    const auto path = fresh_db("newer");
    { Database db(path); }
    sqlite3* raw = nullptr;
    ASSERT_EQ(sqlite3_open(path.c_str(), &raw), SQLITE_OK);
    sqlite3_exec(raw, "PRAGMA user_version = 99", nullptr, nullptr, nullptr);
    sqlite3_close(raw);
    try {
        Database db(path);
        FAIL() << "a newer schema must be refused";
    } catch (const StoreError& e) {
        EXPECT_NE(std::string(e.what()).find("schema version 99 is newer"), std::string::npos)
            << e.what();
    }
}

TEST(Store, ModelRoundTripIsBitForBit) {
    const auto path = fresh_db("model");
    ModelRow m;
    m.name = "m";
    m.network_fingerprint = "abc";
    m.network_path = "net.net.xml";
    m.vclass = "bus";
    m.features = {"travel_time", "turn_left", "turn_uturn", "lanes", "length"};
    m.weights = {0.1 + 0.2, 1.0 / 3.0, std::numeric_limits<double>::denorm_min(),
                 std::nextafter(1.0, 2.0), 123456789.123456789};
    m.l2 = 0.7;
    m.metrics_json = R"({"status":"converged"})";
    { Database(path).save_model(m); }
    const auto back = Database(path).model("m");  // a new connection: what is on disk
    ASSERT_TRUE(back);
    EXPECT_EQ(back->features, m.features);
    ASSERT_EQ(back->weights.size(), m.weights.size());
    EXPECT_EQ(
        std::memcmp(back->weights.data(), m.weights.data(), m.weights.size() * sizeof(double)), 0);
    EXPECT_EQ(back->l2, m.l2);
    EXPECT_EQ(back->metrics_json, m.metrics_json);
    EXPECT_EQ(back->network_fingerprint, "abc");
    EXPECT_EQ(back->vclass, "bus");
    EXPECT_FALSE(back->created.empty());
    // saving again under the same name replaces it
    m.weights[0] = 5;
    Database(path).save_model(m);
    EXPECT_EQ(Database(path).models().size(), 1u);
    EXPECT_EQ(Database(path).model("m")->weights[0], 5);
}

TEST(Store, TripsRoundTripAndFailedWritesLeaveNothing) {
    const auto path = fresh_db("trips");
    Database db(path);
    const auto net = db.network("a.net.xml", "fp1", 10, 20);
    EXPECT_EQ(db.network("a.net.xml", "fp1", 10, 20), net);  // same fingerprint, same id
    TripRow a;
    a.edges = {"e1", "e2", "-e3#0"};
    a.times = {0, 12.5, 30.25};
    a.source = "s1";
    TripRow b = a;
    b.times.clear();
    b.split = "test";
    db.add_trips(net, {a, b});
    auto all = db.trips("fp1");
    ASSERT_EQ(all.size(), 2u);
    EXPECT_EQ(all[0].edges, a.edges);
    EXPECT_EQ(all[0].times, a.times);
    EXPECT_TRUE(all[1].times.empty());
    EXPECT_EQ(db.trips("fp1", "test").size(), 1u);
    EXPECT_TRUE(db.trips("other").empty());
    EXPECT_TRUE(db.has_source("s1"));

    TripRow bad = a;
    bad.split = "bogus";  // violates the CHECK constraint after a good row was written
    EXPECT_THROW(db.add_trips(net, {a, a, bad}), StoreError);
    EXPECT_EQ(db.trips("fp1").size(), 2u);
}

// A network's trips of one split, cut into shares for the processes of a distributed run:
// in id order, every trip in exactly one share, sizes within one of each other (6 trips in 4
// shares: 1, 2, 1, 2, counted by hand), other networks' and other splits' trips in none, and
// a trip added after the cut in none either.
TEST(Store, TripSharesCutOneSplitInOrderIntoNearlyEqualShares) {
    Database db(fresh_db("shares"));
    const auto a = db.network("a.net.xml", "fpa", 10, 20), b = db.network("b.net.xml", "fpb", 1, 1);
    auto row = [](const char* split, std::string source) {
        TripRow r;
        r.edges = {"e1", "e2"};
        r.split = split;
        r.source = std::move(source);
        return r;
    };
    // interleaved: network a's train trips are the 1st, 3rd, 4th, 6th, 8th and 9th added
    const char* splits[] = {"train", "validation", "train", "train", "test",
                            "train", "validation", "train", "train"};
    for (int i = 0; i < 9; ++i) {
        db.add_trips(a, {row(splits[i], "a" + std::to_string(i))});
        db.add_trips(b, {row("train", "b" + std::to_string(i))});
    }
    const auto train = db.trips("fpa", "train");
    ASSERT_EQ(train.size(), 6u);
    auto ids = [](const std::vector<TripRow>& rows) {
        std::vector<std::int64_t> out;
        for (const auto& r : rows) out.push_back(r.id);
        return out;
    };
    for (std::size_t parts = 1; parts <= 8; ++parts) {
        const auto bounds = db.trip_shares("fpa", "train", parts);
        ASSERT_EQ(bounds.size(), parts + 1);
        std::vector<std::int64_t> joined;
        std::size_t smallest = 99, largest = 0;
        for (std::size_t i = 0; i < parts; ++i) {
            const auto share = db.trips("fpa", "train", bounds[i], bounds[i + 1]);
            for (const auto& r : share) EXPECT_EQ(r.split, "train");
            smallest = std::min(smallest, share.size()), largest = std::max(largest, share.size());
            const auto these = ids(share);
            joined.insert(joined.end(), these.begin(), these.end());
        }
        EXPECT_EQ(joined, ids(train)) << parts << " shares";
        EXPECT_LE(largest - smallest, 1u) << parts << " shares";
    }
    const auto four = db.trip_shares("fpa", "train", 4);
    std::vector<std::size_t> sizes;
    for (std::size_t i = 0; i < 4; ++i)
        sizes.push_back(db.trips("fpa", "train", four[i], four[i + 1]).size());
    EXPECT_EQ(sizes, (std::vector<std::size_t>{1, 2, 1, 2}));
    // a trip added after the cut is in no share
    const auto two = db.trip_shares("fpa", "train", 2);
    db.add_trips(a, {row("train", "late")});
    EXPECT_EQ(db.trips("fpa", "train", two[0], two[1]).size() +
                  db.trips("fpa", "train", two[1], two[2]).size(),
              6u);
    for (const auto bound : db.trip_shares("fpa", "none", 3)) EXPECT_EQ(bound, 0);
    EXPECT_THROW(db.trip_shares("fpa", "train", 0), std::invalid_argument);
}

TEST(Store, MigratesAVersionOneDatabaseKeepingItsData) {
    const auto path = fresh_db("v1");
    sqlite3* raw = nullptr;
    ASSERT_EQ(sqlite3_open(path.c_str(), &raw), SQLITE_OK);
    std::ifstream in(std::string(ROUTEPREF_SOURCE_DIR) + "/tests/fixtures/schema_v1.sql");
    const std::string sql((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    ASSERT_FALSE(sql.empty());
    ASSERT_EQ(sqlite3_exec(raw, sql.c_str(), nullptr, nullptr, nullptr), SQLITE_OK);
    sqlite3_close(raw);
    Database db(path);
    EXPECT_EQ(db.schema_version(), Database::kSchemaVersion);
    const auto trips = db.trips("fp1");
    ASSERT_EQ(trips.size(), 1u);
    EXPECT_EQ(trips[0].edges, (std::vector<std::string>{"e1", "e2"}));
    EXPECT_EQ(trips[0].times, (std::vector<double>{0.0, 4.5}));
    EXPECT_EQ(trips[0].trace_id, 0);
    ASSERT_TRUE(db.model("m"));
    EXPECT_EQ(db.model("m")->weights, std::vector<double>{1.0});
    EXPECT_EQ(db.model("m")->vclass, "passenger");  // models before version 3 were for cars
    EXPECT_TRUE(db.traces().empty());
}

TEST(Store, TraceFilesAreStoredOnceAndMatchesPointBackToThem) {
    Database db(fresh_db("traces"));
    TraceRow t;
    t.name = "car 7";
    t.line = 2;
    t.points = {{8.61, 41.15, 0, 7.5, 90}, {8.6105, 41.1502, 15}, {8.611, 41.1504, 30}};
    TraceFileRow f{"gps.csv", "abc123", "csv", {"gps.csv:9: bad lat in row: x"}};
    EXPECT_TRUE(db.add_trace_file(f, {t}));
    f.path = "copy-of-gps.csv";  // same content under another name
    EXPECT_FALSE(db.add_trace_file(f, {t, t}));
    auto traces = db.traces();
    ASSERT_EQ(traces.size(), 1u);
    EXPECT_EQ(traces[0].name, "car 7");
    EXPECT_EQ(traces[0].file, "gps.csv");
    ASSERT_EQ(traces[0].points.size(), 3u);
    EXPECT_EQ(traces[0].points[1].lon, 8.6105);  // doubles round-trip exactly
    EXPECT_EQ(traces[0].points[2].t, 30);
    EXPECT_EQ(traces[0].points[0].speed, 7.5);
    EXPECT_EQ(traces[0].points[0].heading, 90);
    EXPECT_TRUE(std::isnan(traces[0].points[1].speed));  // NULL: the file had none

    const auto net = db.network("n.net.xml", "fpn", 3, 2);
    MatchRow m;
    m.trace_id = traces[0].id;
    m.matcher_json = R"({"sigma_m":10})";
    m.unmatched = {{2, 2}};
    TripRow trip;
    trip.edges = {"a", "b"};
    trip.times = {0, 10};
    trip.exit_times = {10, 15};
    trip.confidence = 0.75;
    trip.first_point = 0, trip.last_point = 1;
    trip.source = "trace:gps.csv#car 7";
    m.trips = {trip};
    db.add_matches(net, {m});
    EXPECT_TRUE(db.traces(net).empty());  // matched on this network
    EXPECT_EQ(db.traces(net + 1).size(), 1u);
    const auto trips = db.trips("fpn");
    ASSERT_EQ(trips.size(), 1u);
    EXPECT_EQ(trips[0].trace_id, traces[0].id);
    EXPECT_EQ(trips[0].exit_times, trip.exit_times);
    EXPECT_EQ(trips[0].confidence, 0.75);
    EXPECT_EQ(trips[0].last_point, 1u);

    // a second match of the same trace on the same network violates UNIQUE: nothing of the
    // batch is written, including the trips of the first (valid) match in it
    ASSERT_TRUE(db.add_trace_file({"more.csv", "def456", "csv", {}}, {t}));
    MatchRow other = m;
    other.trace_id = db.traces(net).at(0).id;  // the new, unmatched trace
    EXPECT_THROW(db.add_matches(net, {other, m}), StoreError);
    EXPECT_EQ(db.trips("fpn").size(), 1u);
    EXPECT_EQ(db.traces(net).size(), 1u);
}

TEST(Store, NestedTransactionsCommitOrRollBackAsOne) {
    Database db(fresh_db("nested"));
    TraceRow t;
    t.name = "a";
    t.points = {{1, 2, 0}};
    EXPECT_THROW(db.transaction([&] {
        db.add_trace_file({"a.gpx", "h1", "gpx", {}}, {t});
        db.add_trace_file({"b.gpx", "h2", "gpx", {}}, {t});
        throw std::runtime_error("the third file is malformed");
    }),
                 std::runtime_error);
    EXPECT_TRUE(db.traces().empty());
    db.transaction([&] {
        db.add_trace_file({"a.gpx", "h1", "gpx", {}}, {t});
        db.add_trace_file({"b.gpx", "h2", "gpx", {}}, {t});
    });
    EXPECT_EQ(db.traces().size(), 2u);
}

TEST(Store, SplitIsDeterministicAndNearEightyTenTen) {
    int counts[3] = {0, 0, 0};
    for (int i = 0; i < 10000; ++i) {
        const auto s = split_for("src#" + std::to_string(i));
        EXPECT_EQ(s, split_for("src#" + std::to_string(i)));
        counts[s == "train" ? 0 : s == "validation" ? 1 : 2]++;
    }
    EXPECT_NEAR(counts[0], 8000, 200);
    EXPECT_NEAR(counts[1], 1000, 150);
    EXPECT_NEAR(counts[2], 1000, 150);
}

}  // namespace
}  // namespace routepref::store
