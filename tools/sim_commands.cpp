// routepref simulate / validate / demo: drivers with known preferences in SUMO (libsumo), their
// traces through the same trip log, matcher and trainer as real GPS data, and a check that
// what was learned is what was put in.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "graph/features.hpp"
#include "graph/fingerprint.hpp"
#include "maxent/likelihood.hpp"
#include "maxent/move_cost.hpp"
#include "maxent/sampler.hpp"
#include "predict/evaluation.hpp"
#include "predict/route_model.hpp"
#include "sim/harness.hpp"
#include "store/database.hpp"
#include "tools/commands.hpp"
#include "tools/common.hpp"
#include "tools/pipeline.hpp"

namespace routepref::tools {

using graph::EdgeIndex;
using nlohmann::json;

namespace {

Eigen::VectorXd weights_of(const Profile& p) {
    return Eigen::Map<const Eigen::VectorXd>(p.weights.data(),
                                             static_cast<Eigen::Index>(p.weights.size()));
}

// The trace file a simulation is stored as: its name says what was simulated, its hash
// (of that and the network) makes simulating the same thing twice add nothing.
store::TraceFileRow simulation_file(const graph::RoadGraph& g, const Profile& p,
                                    const SimulateOptions& o) {
    std::ostringstream name;
    // the network's canonical path: the same simulation from another working directory is
    // still the same simulation
    name << "simulation:" << std::filesystem::weakly_canonical(o.net).string()
         << ":profile=" << p.name << ":vehicles=" << o.vehicles << ":seed=" << o.seed
         << ":sigma=" << o.noise.sigma_m << ":period=" << o.noise.period_s
         << ":dropout=" << o.noise.dropout;
    std::ostringstream key;
    key << name.str() << ":" << graph::fingerprint(g) << ":" << json(p.features).dump()
        << json(p.weights).dump() << ":" << o.min_distance_m << ":" << o.max_distance_m << ":"
        << o.depart_every_s << ":loop-free";
    std::ostringstream hash;
    hash << std::hex << content_hash(key.str());
    return {name.str(), hash.str(), "simulation", {}};
}

struct Simulated {
    store::TraceFileRow file;
    std::size_t vehicles = 0, stored = 0, not_arrived = 0, teleported = 0;
    bool already = false;
};

// Samples the true routes, drives them and stores the traces (true routes beside them).
Simulated simulate_into(store::Database& db, const graph::RoadGraph& g, const Profile& p,
                        const SimulateOptions& o) {
    Simulated s;
    s.file = simulation_file(g, p, o);
    s.vehicles = o.vehicles;
    if (db.has_trace_file(s.file.content_hash)) {
        std::cerr << "this simulation is stored already (" << s.file.path << ")\n";
        s.already = true;
        for (const auto& t : db.traces(0, false)) s.stored += t.file == s.file.path;
        return s;
    }
    maxent::SampleOptions so;
    so.trips = o.vehicles;
    so.seed = o.seed;
    so.min_distance_m = o.min_distance_m;
    so.max_distance_m = o.max_distance_m;
    so.loop_free = true;  // simulated drivers do not circle a block
    std::cerr << "sampling " << o.vehicles << " loop-free routes from profile '" << p.name
              << "' ...\n";
    const auto routes = maxent::sample_trips(
        g, maxent::model_features(g, p.features, maxent::convergent_move_cost(g)), weights_of(p),
        so);
    std::vector<sim::VehiclePlan> plans;
    for (std::size_t i = 0; i < routes.size(); ++i)
        plans.push_back({"veh" + std::to_string(i), edge_ids(g, routes[i].edges),
                         static_cast<double>(i) * o.depart_every_s});
    std::cerr << "simulating " << plans.size() << " vehicles in SUMO ...\n";
    sim::SimulationOptions sim_options;
    sim_options.net = o.net;
    sim_options.seed = o.seed;
    sim_options.noise = o.noise;
    const auto records = sim::run(sim_options, plans);
    std::vector<store::TraceRow> rows;
    for (const auto& r : records) {
        if (r.arrival < 0) {
            ++s.not_arrived;
            continue;
        }
        if (r.teleported) {  // its trace jumps; not a route anyone drove
            ++s.teleported;
            continue;
        }
        if (r.trace.size() < 2) continue;
        store::TraceRow row;
        row.name = r.id;
        for (const auto& f : r.trace) row.points.push_back({f.t, f.lon, f.lat});
        row.truth_edges = r.driven;
        rows.push_back(std::move(row));
    }
    db.add_trace_file(s.file, rows);
    s.stored = rows.size();
    std::cerr << "stored " << s.stored << " traces (" << s.not_arrived
              << " vehicles did not arrive, " << s.teleported << " were teleported)\n";
    return s;
}

json simulated_json(const Simulated& s) {
    return {{"file", s.file.path},        {"vehicles", s.vehicles},
            {"traces_stored", s.stored},  {"not_arrived", s.not_arrived},
            {"teleported", s.teleported}, {"already_stored", s.already}};
}

// Drives each route of `routes` (one vehicle each, departing every `every` s) and returns the
// vehicles that arrived and their mean travel time.
json drive(const std::string& net, const graph::RoadGraph& g,
           const std::vector<std::vector<EdgeIndex>>& routes, double every, std::uint64_t seed) {
    std::vector<sim::VehiclePlan> plans;
    for (std::size_t i = 0; i < routes.size(); ++i) {
        sim::VehiclePlan p;
        p.id =
            std::string("v").append(std::to_string(i));  // (GCC 12 -Wrestrict misfires on "v" + s)
        p.depart = static_cast<double>(i) * every;
        for (auto e : routes[i]) p.edges.push_back(g.edge_id(e));
        plans.push_back(std::move(p));
    }
    sim::SimulationOptions o;
    o.net = net;
    o.seed = seed;
    o.noise.sigma_m = 0;
    o.progress = false;
    const auto records = sim::run(o, plans);
    double total = 0;
    std::size_t arrived = 0;
    for (const auto& r : records)
        if (r.travel_time() >= 0) total += r.travel_time(), ++arrived;
    return {{"vehicles", routes.size()},
            {"arrived", arrived},
            {"mean_travel_time_s", arrived ? total / static_cast<double>(arrived) : 0.0}};
}

struct ValidationRun {
    json report;
    std::vector<std::string> features;
    std::vector<double> truth, learned;
};

// simulate -> match -> train -> evaluate on the true routes of the test split; with
// `drive_again`, the demonstrations, learned and shortest-time routes are driven in SUMO.
ValidationRun run_validation(store::Database& db, const graph::RoadGraph& g, const Profile& p,
                             const ValidateOptions& o, bool drive_again) {
    const auto t0 = std::chrono::steady_clock::now();
    auto seconds = [&] {
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    };
    json report = {{"network", o.sim.net},
                   {"profile", p.name},
                   {"noise",
                    {{"sigma_m", o.sim.noise.sigma_m},
                     {"period_s", o.sim.noise.period_s},
                     {"dropout", o.sim.noise.dropout}}}};
    const auto simulated = simulate_into(db, g, p, o.sim);
    report["simulation"] = simulated_json(simulated);
    report["simulation"]["seconds"] = seconds();
    report["matching"] = match_stored_traces(db, g, o.sim.net, o.matcher, o.split);

    // How well the matched trips cover the true routes (share of the true length).
    const auto traces = db.traces(0, false);  // their names and true routes suffice
    std::map<std::int64_t, std::vector<std::string>> matched_edges;
    for (const auto& t : db.trips(graph::fingerprint(g)))
        if (t.trace_id)
            matched_edges[t.trace_id].insert(matched_edges[t.trace_id].end(), t.edges.begin(),
                                             t.edges.end());
    double true_length = 0, covered = 0;
    std::vector<maxent::Trip> test;
    for (const auto& t : traces) {
        if (t.file != simulated.file.path || t.truth_edges.empty()) continue;
        const auto truth = edge_indices(g, t.truth_edges);
        const auto& got = matched_edges[t.id];
        for (std::size_t i = 0; i < truth.size(); ++i) {
            const double len = g.length_m(EdgeIndex(truth[i]));
            true_length += len;
            if (std::find(got.begin(), got.end(), t.truth_edges[i]) != got.end()) covered += len;
        }
        if (store::split_for(trace_source(t)) == "test") test.push_back({truth});
    }
    report["matching"]["true_length_matched"] = true_length > 0 ? covered / true_length : 0.0;
    report["matching"]["seconds"] = seconds();

    const std::string name = o.model.empty() ? "validate-" + p.name : o.model;
    const auto model =
        train_into(db, g, o.sim.net, name, p.features, o.l2, o.max_iterations, o.threads);
    const auto metrics = json::parse(model.metrics_json);
    report["training"] = {
        {"model", name},  {"status", metrics["status"]},     {"iterations", metrics["iterations"]},
        {"l2", model.l2}, {"trips", metrics["train_trips"]}, {"seconds", seconds()}};
    const Eigen::VectorXd truth = weights_of(p);
    const Eigen::Map<const Eigen::VectorXd> learned(
        model.weights.data(), static_cast<Eigen::Index>(model.weights.size()));
    const double cosine = learned.dot(truth) / (learned.norm() * truth.norm());
    report["weights"] = json::array();
    for (std::size_t i = 0; i < p.features.size(); ++i)
        report["weights"].push_back(
            {{"feature", p.features[i]}, {"true", p.weights[i]}, {"learned", model.weights[i]}});
    report["cosine"] = cosine;

    if (test.empty()) throw std::runtime_error("no test trips: simulate more vehicles");
    std::cerr << "evaluating on the true routes of " << test.size() << " test trips ...\n";
    const auto f = maxent::model_features(g, p.features, maxent::convergent_move_cost(g));
    const predict::RouteModel learned_model(g, f, learned);
    const predict::RouteModel true_model(g, f, truth);
    const predict::RouteModel fastest(g, graph::compute_features(g, {"travel_time"}),
                                      Eigen::VectorXd::Ones(1));
    const std::vector<predict::RouteMetrics> routes = {
        predict::evaluate_routes(g, "learned", predict::most_likely_routes(learned_model), test),
        predict::evaluate_routes(g, "true_profile", predict::most_likely_routes(true_model), test),
        predict::evaluate_routes(g, "shortest_time", predict::most_likely_routes(fastest), test)};
    // NLL through the likelihood: one factorisation for all test trips.
    const maxent::Likelihood test_likelihood(g, f, test);
    const double n_test = static_cast<double>(test.size());
    const double nll[] = {test_likelihood.evaluate(learned).nll / n_test,
                          test_likelihood.evaluate(truth).nll / n_test};
    report["routes"] = json::array();
    for (std::size_t i = 0; i < routes.size(); ++i)
        report["routes"].push_back({{"method", routes[i].method},
                                    {"distance_match", routes[i].distance_match},
                                    {"share_90", routes[i].share_90},
                                    {"exact", routes[i].exact},
                                    {"nll_per_trip", i < 2 ? json(nll[i]) : json(nullptr)}});
    const auto prior = prior_from_log(db, g);
    report["destinations"] = json::array();
    try {
        predict::DestinationPredictor predictor(g, learned_model.path_sums(), prior);
        for (const auto& d : predict::evaluate_destinations(g, predictor, prior, test, {0.5}))
            report["destinations"].push_back(
                {{"method", d.method == "model" ? "learned" : d.method},
                 {"observed", d.fraction},
                 {"top1", d.top1},
                 {"top5", d.top5},
                 {"mean_error_m", d.mean_error_m}});
    } catch (const std::runtime_error& e) {  // a model whose Z diverges (no move cost)
        report["destinations_error"] = e.what();
        std::cerr << "destinations not evaluated: " << e.what() << "\n";
    }

    if (drive_again) {
        std::cerr << "driving the demonstrations, the learned and the shortest-time routes of the "
                     "test trips in SUMO ...\n";
        std::vector<std::vector<EdgeIndex>> demos, by_model, by_time;
        for (const auto& t : test) {
            const EdgeIndex from(t.edges.front()), to(t.edges.back());
            const auto a = learned_model.most_likely(from, to);
            const auto b = fastest.most_likely(from, to);
            if (!a || !b) continue;
            std::vector<EdgeIndex> d;
            for (auto e : t.edges) d.push_back(EdgeIndex(e));
            demos.push_back(d), by_model.push_back(a->edges), by_time.push_back(b->edges);
        }
        // the test vehicles keep their share of the original departures' spacing
        const double every = o.sim.depart_every_s * static_cast<double>(o.sim.vehicles) /
                             static_cast<double>(std::max<std::size_t>(1, demos.size()));
        report["driven"] = {{"demonstrations", drive(o.sim.net, g, demos, every, o.sim.seed)},
                            {"learned", drive(o.sim.net, g, by_model, every, o.sim.seed)},
                            {"shortest_time", drive(o.sim.net, g, by_time, every, o.sim.seed)}};
    }

    const double dm_learned = routes[0].distance_match, dm_time = routes[2].distance_match;
    json reasons = json::array();
    if (cosine < 0.95) reasons.push_back("cosine(learned, true) below 0.95");
    if (dm_learned < 0.9) reasons.push_back("distance match of the learned routes below 90 %");
    if (dm_learned < dm_time + 0.05)
        reasons.push_back("learned routes not clearly closer to the drivers' than shortest time");
    report["reproduces_drivers"] = reasons.empty();
    report["reasons"] = reasons;
    report["seconds"] = seconds();
    return {report, p.features, p.weights, model.weights};
}

void print_weights(const ValidationRun& v) {
    std::cout << std::left << std::setw(20) << "feature" << std::right << std::setw(10) << "true"
              << std::setw(10) << "learned\n";
    for (std::size_t i = 0; i < v.features.size(); ++i)
        std::cout << std::left << std::setw(20) << v.features[i] << std::right << std::fixed
                  << std::setprecision(3) << std::setw(10) << v.truth[i] << std::setw(10)
                  << v.learned[i] << "\n";
    std::cout << "\ncosine(learned, true)  " << std::setprecision(4)
              << v.report["cosine"].get<double>() << "\n";
}

void print_routes(const json& report) {
    std::cout << "\nroutes of the held-out trips (true routes, "
              << "distance match = share of the true route's length)\n"
              << std::left << std::setw(16) << "method" << std::right << std::setw(12)
              << "dist.match" << std::setw(8) << ">=90%" << std::setw(8) << "exact\n";
    for (const auto& r : report["routes"])
        std::cout << std::left << std::setw(16) << r["method"].get<std::string>() << std::right
                  << std::setprecision(3) << std::setw(12) << r["distance_match"].get<double>()
                  << std::setw(8) << r["share_90"].get<double>() << std::setw(8)
                  << r["exact"].get<double>() << "\n";
    if (report.contains("destinations_error")) {
        std::cout << "\ndestinations not evaluated: "
                  << report["destinations_error"].get<std::string>() << "\n";
        return;
    }
    std::cout << "\ndestinations after half of each held-out trip\n"
              << std::left << std::setw(16) << "method" << std::right << std::setw(8) << "top-1"
              << std::setw(8) << "top-5" << std::setw(12) << "error (m)\n";
    for (const auto& d : report["destinations"])
        std::cout << std::left << std::setw(16) << d["method"].get<std::string>() << std::right
                  << std::setprecision(3) << std::setw(8) << d["top1"].get<double>() << std::setw(8)
                  << d["top5"].get<double>() << std::setw(11) << std::setprecision(0)
                  << d["mean_error_m"].get<double>() << "\n";
}

}  // namespace

int simulate(const SimulateOptions& o) {
    const auto g = load_graph(o.net, o.vclass);
    const Profile p = read_profile(o.profile);
    store::Database db(o.db);
    const auto s = simulate_into(db, g, p, o);
    std::cout << simulated_json(s).dump(2) << "\n";
    return 0;
}

int validate(const ValidateOptions& o) {
    const auto g = load_graph(o.sim.net, o.sim.vclass);
    const Profile p = read_profile(o.sim.profile);
    store::Database db(o.sim.db);
    const auto v = run_validation(db, g, p, o, true);
    if (!o.out.empty()) {
        std::ofstream out(o.out);
        out << v.report.dump(2) << "\n";
        if (!out) throw std::runtime_error(o.out + ": cannot write the report");
    }
    if (o.json) {
        std::cout << v.report.dump(2) << "\n";
        return 0;
    }
    const auto& r = v.report;
    std::cout << "routepref validate: profile '" << p.name << "' on " << o.sim.net << "\n"
              << r["simulation"]["traces_stored"].get<std::size_t>() << " simulated traces ("
              << o.sim.noise.sigma_m << " m noise, every " << o.sim.noise.period_s << " s), "
              << std::fixed << std::setprecision(3)
              << r["matching"]["true_length_matched"].get<double>()
              << " of the true routes' length matched; training "
              << r["training"]["status"].get<std::string>() << "\n\n";
    print_weights(v);
    print_routes(r);
    std::cout << "\ndriven in SUMO (test trips)\n"
              << std::left << std::setw(16) << "routes" << std::right << std::setw(10) << "arrived"
              << std::setw(18) << "mean time (s)\n";
    for (const char* k : {"demonstrations", "learned", "shortest_time"})
        std::cout << std::left << std::setw(16) << k << std::right << std::setw(10)
                  << r["driven"][k]["arrived"].get<std::size_t>() << std::setw(17)
                  << std::setprecision(1) << r["driven"][k]["mean_travel_time_s"].get<double>()
                  << "\n";
    std::cout << "\nverdict: the learned preferences "
              << (r["reproduces_drivers"].get<bool>() ? "reproduce" : "do NOT reproduce")
              << " the drivers'";
    for (const auto& why : r["reasons"]) std::cout << "; " << why.get<std::string>();
    std::cout << "\n";
    return r["reproduces_drivers"].get<bool>() ? 0 : 2;
}

int demo(const DemoOptions& o) {
    for (const char* ext : {"", "-wal", "-shm"}) std::remove((o.db + ext).c_str());
    const auto g = load_graph(o.net, "passenger");
    const Profile p = read_profile(o.profile);
    store::Database db(o.db);
    ValidateOptions vo;
    vo.sim.net = o.net;
    vo.sim.profile = o.profile;
    vo.sim.db = o.db;
    vo.sim.vehicles = o.vehicles;
    vo.sim.seed = o.seed;
    vo.model = "demo";
    const auto v = run_validation(db, g, p, vo, false);
    const auto& r = v.report;
    std::cout << "routepref demo: " << r["simulation"]["traces_stored"].get<std::size_t>()
              << " drivers with profile '" << p.name << "' simulated in SUMO on " << o.net
              << "\nGPS every " << vo.sim.noise.period_s << " s with " << vo.sim.noise.sigma_m
              << " m noise; map matching found " << std::fixed << std::setprecision(3)
              << r["matching"]["true_length_matched"].get<double>()
              << " of the true routes' length\n"
              << "training: " << r["training"]["status"].get<std::string>() << " after "
              << r["training"]["iterations"].get<int>() << " iterations, l2 "
              << std::setprecision(1) << r["training"]["l2"].get<double>() << "\n\n";
    print_weights(v);
    print_routes(r);
    std::cout << "\nstate in " << o.db << "\n";
    return 0;
}

}  // namespace routepref::tools
