#include <gtest/gtest.h>
#include <sqlite3.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>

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
