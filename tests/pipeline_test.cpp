// The trip-log steps of pipeline/: conversions, imports as transactions, sampling, training
// with its stored metrics, a model opened on its network, evaluation. Oracles: hand-computed
// cases, the store read back through a new connection, the likelihood evaluated afresh.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <thread>

#include "graph/features.hpp"
#include "graph/fingerprint.hpp"
#include "maxent/likelihood.hpp"
#include "maxent/move_cost.hpp"
#include "pipeline/evaluation.hpp"
#include "pipeline/imports.hpp"
#include "pipeline/model.hpp"
#include "pipeline/profile.hpp"
#include "pipeline/steps.hpp"
#include "pipeline/trip_log.hpp"
#include "tests/test_graphs.hpp"
#include "tests/thread_team.hpp"

namespace routepref::pipeline {
namespace {

namespace fs = std::filesystem;

const std::string kDrt = "/usr/share/sumo/tools/game/DRT/osm.net.xml";
const std::string kA10kw = "/usr/share/sumo/tools/game/A10KW/osm.net.xml";

// Per process: ctest runs each test of a fixture in its own process, side by side.
std::string fresh_db(const std::string& name) {
    const auto p = fs::temp_directory_path() /
                   ("routepref_pipeline_" + name + "_" + std::to_string(getpid()) + ".db");
    for (const char* ext : {"", "-wal", "-shm"}) fs::remove(p.string() + ext);
    return p.string();
}

Network grid_network(int rows, int cols, unsigned seed) {
    auto g = testing::grid_graph(rows, cols, seed);
    std::string fp = graph::fingerprint(g);
    return {"grid.net", "passenger", std::move(g), std::move(fp)};
}

std::string write(const std::string& name, const std::string& text) {
    const auto p = (fs::temp_directory_path() / ("routepref_pipeline_" + name)).string();
    std::ofstream(p) << text;
    return p;
}

TEST(TripLog, DemonstrationsEndAtTheirFirstArrivalAndTripsStayWhole) {
    const auto net = grid_network(3, 3, 1);
    const auto& g = net.graph;
    store::TripRow row;
    // j0_0 -> j0_1 -> j1_1 -> j0_1 (back) -> ...: the last edge, j0_1-j1_1, is first reached
    // at position 1, so the demonstration is the first two edges.
    row.edges = {"j0_0-j0_1", "j0_1-j1_1", "j1_1-j0_1", "j0_1-j1_1"};
    const auto whole = to_trips(g, {row});
    const auto cut = to_demonstrations(g, {row});
    ASSERT_EQ(whole.size(), 1u);
    EXPECT_EQ(whole[0].edges.size(), 4u);
    ASSERT_EQ(cut[0].edges.size(), 2u);
    EXPECT_EQ(g.edge_id(cut[0].edges[0]), "j0_0-j0_1");
    EXPECT_EQ(g.edge_id(cut[0].edges[1]), "j0_1-j1_1");
    EXPECT_EQ(edge_ids(g, whole[0].edges), row.edges);
    try {
        edge_indices(g, {"j0_0-j0_1", "nope"});
        FAIL() << "an unknown edge id was accepted";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("'nope'"), std::string::npos) << e.what();
    }
}

// Each process of a team reads and summarises only its share of the stored trips, and then
// every process has all the summaries in id order, to the bit of one process reading them all
// (2 and 3 processes, threads standing in for them, each with its own connection); a trip
// the network cannot take is named by its id.
TEST(TripLog, ATeamSummarisesItsSharesToTheOneProcessBits) {
    const auto net = grid_network(5, 5, 3);
    const auto& g = net.graph;
    const auto path = fresh_db("team_shares");
    {
        store::Database db(path);
        sample_into(db, net, {"p", {"travel_time", "turn_left"}, {0.2, 1.0}}, 60, 4, 0);
    }
    const auto f = maxent::model_features(g, {"travel_time", "turn_left", "turn_right"},
                                          maxent::convergent_move_cost(g));
    store::Database db(path);
    const auto rows = db.trips(net.fingerprint, "train");
    const auto one = maxent::summarise(g, f, to_demonstrations(g, rows));
    ASSERT_GT(one.size(), 30u);
    // the ends and moves, read off the stored edge ids (sampled trips never pass their end)
    ASSERT_EQ(one.size(), rows.size());
    for (std::size_t i = 0; i < rows.size(); ++i) {
        EXPECT_EQ(g.edge_id(graph::EdgeIndex(one[i].origin)), rows[i].edges.front());
        EXPECT_EQ(g.edge_id(graph::EdgeIndex(one[i].destination)), rows[i].edges.back());
        EXPECT_EQ(one[i].moves, rows[i].edges.size() - 1);
    }
    auto expect_same = [&](const std::vector<maxent::TripSummary>& got, const std::string& who) {
        ASSERT_EQ(got.size(), one.size()) << who;
        for (std::size_t i = 0; i < one.size(); ++i) {
            EXPECT_EQ(got[i].origin, one[i].origin) << who << " trip " << i;
            EXPECT_EQ(got[i].destination, one[i].destination) << who << " trip " << i;
            ASSERT_EQ(got[i].moves, one[i].moves) << who << " trip " << i;
            ASSERT_EQ(got[i].counts.size(), one[i].counts.size()) << who << " trip " << i;
            for (Eigen::Index c = 0; c < one[i].counts.size(); ++c)
                EXPECT_EQ(got[i].counts[c], one[i].counts[c]) << who << " trip " << i;
        }
    };
    std::vector<std::size_t> read;
    expect_same(summarised_demonstrations(db, net, "train", f, nullptr, &read), "alone");
    EXPECT_EQ(read, std::vector<std::size_t>{one.size()});
    for (int processes : {2, 3}) {
        const maxent::ThreadTeam team(processes);
        std::vector<std::vector<maxent::TripSummary>> got(static_cast<std::size_t>(processes));
        std::vector<std::vector<std::size_t>> reads(got.size());
        std::vector<std::thread> threads;
        for (int r = 0; r < processes; ++r)
            threads.emplace_back([&, r] {
                const store::Database own(path);
                const auto i = static_cast<std::size_t>(r);
                got[i] =
                    summarised_demonstrations(own, net, "train", f, &team.member(r), &reads[i]);
            });
        for (auto& t : threads) t.join();
        for (std::size_t r = 0; r < got.size(); ++r) {
            const auto who = std::to_string(r) + " of " + std::to_string(processes);
            expect_same(got[r], who);
            EXPECT_EQ(reads[r], reads[0]) << who;
        }
        ASSERT_EQ(reads[0].size(), got.size());
        const auto [least, most] = std::minmax_element(reads[0].begin(), reads[0].end());
        EXPECT_LE(*most - *least, 1u);
        EXPECT_EQ(std::accumulate(reads[0].begin(), reads[0].end(), std::size_t{0}), one.size());
    }
    // a stored trip the network cannot take
    store::TripRow bad;
    bad.edges = {"j0_0-j0_1", "j1_1-j2_1"};
    bad.split = "train";
    bad.source = "bad";
    db.add_trips(db.network(net.path, net.fingerprint, g.num_edges(), g.num_transitions()), {bad});
    const auto id = db.trips(net.fingerprint, "train").back().id;
    try {
        summarised_demonstrations(db, net, "train", f);
        FAIL() << "a trip with a move that is no transition was summarised";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("stored trip " + std::to_string(id) +
                                             ": no transition from edge 'j0_0-j0_1'"),
                  std::string::npos)
            << e.what();
    }
}

TEST(TripLog, PriorCountsTheTrainSplitsDestinationsOnly) {
    const auto net = grid_network(2, 2, 1);
    store::Database db(fresh_db("prior"));
    const auto id = db.network(net.path, net.fingerprint, net.graph.num_edges(), 0);
    auto trip = [](std::vector<std::string> edges, const char* split) {
        store::TripRow r;
        r.edges = std::move(edges);
        r.split = split;
        r.source = "t";
        return r;
    };
    db.add_trips(
        id, {trip({"j0_0-j0_1", "j0_1-j1_1"}, "train"), trip({"j0_0-j1_0", "j1_0-j1_1"}, "train"),
             trip({"j0_1-j0_0", "j0_0-j1_0"}, "train"), trip({"j0_0-j0_1", "j0_1-j1_1"}, "test")});
    const auto prior = prior_from_log(db, net);
    const double n = static_cast<double>(net.graph.num_edges());  // 8
    // 3 train trips, alpha 0.5 on every edge: (count + 0.5) / (3 + 0.5 n)
    const auto p = [&](const char* id) {
        return std::exp(prior.log_prior[net.graph.find_edge(id)->value()]);
    };
    EXPECT_NEAR(p("j0_1-j1_1"), 1.5 / (3 + 0.5 * n), 1e-15);
    EXPECT_NEAR(p("j1_0-j1_1"), 1.5 / (3 + 0.5 * n), 1e-15);
    EXPECT_NEAR(p("j0_0-j1_0"), 1.5 / (3 + 0.5 * n), 1e-15);
    EXPECT_NEAR(p("j0_0-j0_1"), 0.5 / (3 + 0.5 * n), 1e-15);  // the test trip does not count
}

// Ten trips stored with their hash splits and start times out of order. By time, with shares
// 0.2 and 0.3, the three latest test and the two before them validate; by hash, each trip goes
// back to store::split_for of "SOURCE#N", N its number within its source.
TEST(Splits, ByTimeTrainsOnThePastAndByHashRestoresTheStoredSplits) {
    const auto net = grid_network(3, 3, 1);
    store::Database db(fresh_db("splits"));
    const auto id =
        db.network(net.path, net.fingerprint, net.graph.num_edges(), net.graph.num_transitions());
    const double starts[] = {50, 10, 90, 30, 70, 20, 100, 60, 40, 80};
    std::vector<store::TripRow> rows;
    for (std::size_t i = 0; i < 10; ++i) {
        store::TripRow r;
        r.edges = {"j0_0-j0_1", "j0_1-j1_1"};
        r.times = {starts[i], starts[i] + 5};
        r.source = i < 6 ? "file:a" : "file:b";
        r.split = "train";
        rows.push_back(r);
    }
    db.add_trips(id, rows);
    auto starts_of = [&](const std::string& split) {
        std::vector<double> out;
        for (const auto& t : db.trips(net.fingerprint, split)) out.push_back(t.times.front());
        std::sort(out.begin(), out.end());
        return out;
    };
    const auto by_time = assign_splits(db, net, {"time", 0.2, 0.3});
    EXPECT_EQ(starts_of("test"), (std::vector<double>{80, 90, 100}));
    EXPECT_EQ(starts_of("validation"), (std::vector<double>{60, 70}));
    EXPECT_EQ(starts_of("train"), (std::vector<double>{10, 20, 30, 40, 50}));
    EXPECT_EQ(by_time.test_from, 80.0);
    EXPECT_EQ(by_time.validation_from, 60.0);
    EXPECT_EQ(by_time.train, 5u);

    const auto by_hash = assign_splits(db, net, {"hash", 0, 0});
    const auto all = db.trips(net.fingerprint);
    ASSERT_EQ(all.size(), 10u);
    std::size_t train = 0;
    for (std::size_t i = 0; i < 10; ++i) {
        const auto key = i < 6 ? "file:a#" + std::to_string(i) : "file:b#" + std::to_string(i - 6);
        EXPECT_EQ(all[i].split, store::split_for(key)) << key;
        train += all[i].split == "train";
    }
    EXPECT_EQ(by_hash.train, train);
    EXPECT_THROW(assign_splits(db, net, {"time", 0.6, 0.5}), std::invalid_argument);  // no train

    // a trip without times: refused, and nothing moves
    store::TripRow untimed;
    untimed.edges = {"j0_0-j0_1"};
    untimed.source = "sample:x";
    db.add_trips(id, {untimed});
    EXPECT_THROW(assign_splits(db, net, {"time", 0.1, 0.1}), std::invalid_argument);
    for (std::size_t i = 0; i < 10; ++i)
        EXPECT_EQ(db.trips(net.fingerprint).at(i).split, all[i].split);
}

TEST(Imports, ABadTripFileImportsNothingAndTheSameFileTwiceAddsNothing) {
    const auto net = grid_network(3, 3, 1);
    const auto path = fresh_db("trip_files");
    const auto good = write("good.txt", "j0_0-j0_1 j0_1-j0_2\nj1_0-j1_1 j1_1-j1_2 j1_2-j2_2\n");
    const auto bad = write("bad.txt", "j0_0-j0_1 j0_1-j0_2\nj0_0-j0_1 nope\n");
    {
        store::Database db(path);
        EXPECT_THROW(import_trip_files(db, net, {good, bad}), std::runtime_error);
    }
    store::Database db(path);
    EXPECT_TRUE(db.trips(net.fingerprint).empty());
    const auto first = import_trip_files(db, net, {good});
    EXPECT_EQ(first.imported, 2u);
    EXPECT_EQ(first.skipped_files, 0u);
    // the same file under two other paths, and twice in one call: known by its content
    const auto dir = fs::path(good).parent_path().string();
    const auto name = fs::path(good).filename().string();
    const auto again =
        import_trip_files(db, net, {dir + "/./" + name, dir + "//" + name, good, good});
    EXPECT_EQ(again.imported, 0u);
    EXPECT_EQ(again.skipped_files, 4u);
    // the same trips on another network are other trips
    const auto other = grid_network(3, 4, 1);
    EXPECT_EQ(import_trip_files(db, other, {good}).imported, 2u);
    const auto trips = store::Database(path).trips(net.fingerprint);
    ASSERT_EQ(trips.size(), 2u);  // once, whatever the path
    EXPECT_EQ(trips[1].edges, (std::vector<std::string>{"j1_0-j1_1", "j1_1-j1_2", "j1_2-j2_2"}));
}

TEST(Imports, TraceFilesAreOneTransactionAndCountedAsStored) {
    const auto path = fresh_db("trace_files");
    const std::string fixtures = std::string(ROUTEPREF_SOURCE_DIR) + "/tests/fixtures/";
    TraceImportSettings csv;
    csv.columns.id = "vehicle", csv.columns.time = "timestamp";
    csv.columns.lat = "latitude", csv.columns.lon = "longitude";
    {
        store::Database db(path);
        // the bad file fails to parse: the good one before it is not stored either
        EXPECT_THROW(import_trace_files(
                         db, {fixtures + "traces_good.csv", fixtures + "traces_bad.csv"}, csv),
                     importers::ParseError);
        EXPECT_TRUE(db.traces().empty());
    }
    store::Database db(path);
    const auto r = import_trace_files(db, {fixtures + "traces_good.csv"}, csv);
    ASSERT_EQ(r.files.size(), 1u);
    EXPECT_EQ(r.files[0].format, "csv");  // detected from the name and header
    EXPECT_TRUE(r.files[0].imported);
    std::size_t points = 0;
    for (const auto& t : store::Database(path).traces()) points += t.points.size();
    EXPECT_EQ(r.files[0].points, points);
    EXPECT_EQ(r.imported_traces, store::Database(path).traces().size());
    EXPECT_EQ(import_trace_files(db, {fixtures + "traces_good.csv"}, csv).imported_traces, 0u);
}

// The public Porto data repeats trip ids: every trace is stored, the repeat named by its line,
// and the warning names both lines. (It used to fail the import with a raw SQL error.)
TEST(Imports, ARepeatedTraceIdKeepsEveryTrace) {
    const auto path = fresh_db("repeated_ids");
    const auto file = write(
        "repeated.csv",
        "TRIP_ID,CALL_TYPE,ORIGIN_CALL,ORIGIN_STAND,TAXI_ID,TIMESTAMP,DAY_TYPE,MISSING_DATA,"
        "POLYLINE\n"
        "7,C,,,1,1372636858,A,False,\"[[-8.6186,41.1414],[-8.6185,41.1413]]\"\n"
        "8,C,,,1,1372636900,A,False,\"[[-8.6100,41.1500],[-8.6101,41.1501]]\"\n"
        "7,C,,,2,1372637000,A,False,\"[[-8.6200,41.1600],[-8.6201,41.1601],[-8.6202,41.1602]]\"\n");
    store::Database db(path);
    const auto r = import_trace_files(db, {file}, {});
    ASSERT_EQ(r.files.size(), 1u);
    EXPECT_EQ(r.files[0].format, "porto");
    EXPECT_EQ(r.imported_traces, 3u);
    ASSERT_EQ(r.files[0].warnings.size(), 1u);
    EXPECT_EQ(r.files[0].warnings[0],
              file + ":4: trace id '7' repeats the one at line 2; stored as '7#line4'");
    const auto traces = store::Database(path).traces();
    ASSERT_EQ(traces.size(), 3u);
    EXPECT_EQ(traces[0].name, "7");
    EXPECT_EQ(traces[2].name, "7#line4");
    EXPECT_EQ(traces[2].points.size(), 3u);
}

// Trips sampled from a profile, a model trained on them and opened again from the store.
class Trained : public ::testing::Test {
  protected:
    static void SetUpTestSuite() {
        db_path = new std::string(fresh_db("trained"));
        net = new Network(load_network(kDrt, "passenger"));
        store::Database db(*db_path);
        sample_report = new SampleReport(sample_into(db, *net, profile(), 400, 5, 300));
        TrainSettings s;
        s.model = "m";
        s.features = profile().features;
        train_report = new TrainReport(train_into(db, *net, s));
    }
    static void TearDownTestSuite() {
        for (const char* ext : {"", "-wal", "-shm"}) fs::remove(*db_path + ext);
        delete db_path, delete net, delete sample_report, delete train_report;
    }
    static Profile profile() {
        return {"p", {"travel_time", "turn_left", "turn_uturn"}, {0.2, 1.0, 2.0}};
    }
    static std::string* db_path;
    static Network* net;
    static SampleReport* sample_report;
    static TrainReport* train_report;
};
std::string* Trained::db_path = nullptr;
Network* Trained::net = nullptr;
SampleReport* Trained::sample_report = nullptr;
TrainReport* Trained::train_report = nullptr;

TEST_F(Trained, SamplingStoresOnceWithSplitsByTheirKey) {
    EXPECT_EQ(sample_report->added, 400u);
    store::Database db(*db_path);
    const auto all = db.trips(net->fingerprint);
    ASSERT_EQ(all.size(), 400u);
    std::size_t train = 0;
    for (std::size_t i = 0; i < all.size(); ++i) {
        EXPECT_EQ(all[i].split, store::split_for(sample_report->source + "#" + std::to_string(i)));
        train += all[i].split == "train";
    }
    EXPECT_EQ(train_report->train_trips, train);
    EXPECT_EQ(sample_into(db, *net, profile(), 400, 5, 300).added, 0u);  // the same sample again
    // the same profile and seed on another network: its own trips
    const auto a10kw = load_network(kA10kw, "passenger");
    EXPECT_EQ(sample_into(db, a10kw, profile(), 400, 5, 300).added, 400u);
    EXPECT_EQ(db.trips(a10kw.fingerprint).size(), 400u);
}

TEST_F(Trained, StoredMetricsAreTheReportAndTheValidationNllIsRecomputable) {
    const auto m = store::Database(*db_path).model("m");
    ASSERT_TRUE(m);
    EXPECT_EQ(m->vclass, "passenger");
    EXPECT_EQ(m->metrics_json, train_report->to_json().dump());
    EXPECT_EQ(train_report->status, "converged");
    // the l2 chosen is the grid's best by validation NLL
    ASSERT_EQ(train_report->l2_grid.size(), 4u);
    double best = INFINITY, best_l2 = -1;
    for (const auto& [l2, nll] : train_report->l2_grid)
        if (nll < best) best = nll, best_l2 = l2;
    EXPECT_EQ(m->l2, best_l2);
    // the validation NLL, evaluated afresh at the stored weights
    const auto& g = net->graph;
    store::Database db(*db_path);
    const auto validation = to_demonstrations(g, db.trips(net->fingerprint, "validation"));
    const auto f = maxent::model_features(g, m->features, maxent::convergent_move_cost(g));
    const maxent::Likelihood lik(g, f, validation);
    const Eigen::Map<const Eigen::VectorXd> theta(m->weights.data(), 3);
    const auto v = lik.evaluate(theta);
    ASSERT_TRUE(train_report->validation_nll_per_trip);
    EXPECT_NEAR(*train_report->validation_nll_per_trip,
                v.nll / static_cast<double>(validation.size()), 1e-9);
}

TEST_F(Trained, OpenModelRefusesAnotherNetworkAndAMissingModel) {
    try {
        OpenModel m(*db_path, "m", kA10kw);
        FAIL() << "a model was opened on another network";
    } catch (const std::runtime_error& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("was trained on network " + net->fingerprint + " (" + kDrt +
                            ") for vClass passenger, not on " + kA10kw),
                  std::string::npos)
            << what;
    }
    try {
        OpenModel m(*db_path, "absent");
        FAIL() << "a missing model was opened";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("no model 'absent' in"), std::string::npos);
    }
}

TEST_F(Trained, OpenModelLoadsItsNetworkAndEvaluationMatchesAPlainDijkstra) {
    const OpenModel m(*db_path, "m");  // its own network, from the path stored with it
    EXPECT_EQ(m.network.fingerprint, net->fingerprint);
    EXPECT_EQ(m.theta.size(), 3);
    EXPECT_EQ(m.move_cost, train_report->move_cost);
    const auto r = evaluate_model(m, "test");
    store::Database db(*db_path);
    const auto test_rows = db.trips(net->fingerprint, "test");
    ASSERT_EQ(r.trips, test_rows.size());
    ASSERT_EQ(r.routes.size(), 3u);
    EXPECT_EQ(r.routes[1].method, "shortest_time");
    // Oracle: the share of each true route's length on edges of the fastest route, from a plain
    // Dijkstra on travel times (no A*, no route model), averaged over the test trips.
    const auto& g = net->graph;
    const auto n = static_cast<Eigen::Index>(g.num_edges());
    Eigen::VectorXd time(n);
    for (Eigen::Index e = 0; e < n; ++e) time(e) = g.travel_time_s(graph::EdgeIndex(e));
    const Eigen::VectorXd no_turn_cost =
        Eigen::VectorXd::Zero(static_cast<Eigen::Index>(g.num_transitions()));
    double sum = 0;
    for (const auto& row : test_rows) {
        const auto truth = edge_indices(g, row.edges);
        const auto p = graph::shortest_path(g, time, no_turn_cost, truth.front(), truth.back());
        ASSERT_TRUE(p);
        double length = 0, shared = 0;
        for (auto e : truth) {
            const double l = g.length_m(e);
            length += l;
            if (std::find(p->edges.begin(), p->edges.end(), e) != p->edges.end()) shared += l;
        }
        sum += shared / length;
    }
    EXPECT_NEAR(r.routes[1].distance_match, sum / static_cast<double>(test_rows.size()), 1e-12);
    // the trips follow the profile, not the clock: the model's routes come closer
    EXPECT_GT(r.routes[0].distance_match, r.routes[1].distance_match + 0.05);
    ASSERT_EQ(r.destinations.size(), 12u);  // model, prior, here after 20, 40, 60, 80 %
    ASSERT_EQ(r.next_edges.size(), 2u);
    EXPECT_GT(r.next_edges[0].choices, 0u);
    const auto j = r.to_json();
    EXPECT_EQ(j["n"], test_rows.size());
    EXPECT_EQ(j["routes"][0]["method"], "model");
}

TEST(Profile, ReadsWeightsAndRefusesUnknownFeaturesNamingTheFile) {
    const auto good = write("good.json", R"({"name": "g", "weights": {"travel_time": 0.5}})");
    const auto p = read_profile(good);
    EXPECT_EQ(p.name, "g");
    EXPECT_EQ(p.features, std::vector<std::string>{"travel_time"});
    EXPECT_EQ(p.theta()(0), 0.5);
    const auto unknown = write("unknown.json", R"({"weights": {"speediness": 1}})");
    EXPECT_THROW(read_profile(unknown), std::exception);
    const auto negative = write("negative.json", R"({"weights": {"travel_time": -1}})");
    try {
        read_profile(negative);
        FAIL();
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find(negative), std::string::npos);
    }
}

}  // namespace
}  // namespace routepref::pipeline
