#include "sim/validation.hpp"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <map>
#include <sstream>

#include "graph/features.hpp"
#include "maxent/likelihood.hpp"
#include "maxent/move_cost.hpp"
#include "maxent/sampler.hpp"
#include "pipeline/trip_log.hpp"
#include "predict/route_model.hpp"

namespace routepref::sim {

using graph::EdgeIndex;
using nlohmann::json;

namespace {

// The trace file a simulation is stored as: its name says what was simulated, its hash
// (of that and the network) makes simulating the same thing twice add nothing.
store::TraceFileRow simulation_file(const pipeline::Network& net, const pipeline::Profile& p,
                                    const SimulationPlan& o) {
    std::ostringstream name;
    // the network's canonical path: the same simulation from another working directory is
    // still the same simulation
    name << "simulation:" << std::filesystem::weakly_canonical(net.path).string()
         << ":profile=" << p.name << ":vehicles=" << o.vehicles << ":seed=" << o.seed
         << ":sigma=" << o.noise.sigma_m << ":period=" << o.noise.period_s
         << ":dropout=" << o.noise.dropout;
    std::ostringstream key;
    key << name.str() << ":" << net.fingerprint << ":" << json(p.features).dump()
        << json(p.weights).dump() << ":" << o.min_distance_m << ":" << o.max_distance_m << ":"
        << o.depart_every_s << ":loop-free";
    std::ostringstream hash;
    hash << std::hex << pipeline::content_hash(key.str());
    return {name.str(), hash.str(), "simulation", {}};
}

// Drives each route (one vehicle each, departing every `every` s) without GPS noise.
Driven drive(const pipeline::Network& net, const std::vector<std::vector<EdgeIndex>>& routes,
             double every, std::uint64_t seed) {
    std::vector<VehiclePlan> plans;
    for (std::size_t i = 0; i < routes.size(); ++i) {
        VehiclePlan p;
        p.id =
            std::string("v").append(std::to_string(i));  // (GCC 12 -Wrestrict misfires on "v" + s)
        p.depart = static_cast<double>(i) * every;
        p.edges = pipeline::edge_ids(net.graph, routes[i]);
        plans.push_back(std::move(p));
    }
    SimulationOptions o;
    o.net = net.path;
    o.seed = seed;
    o.noise.sigma_m = 0;
    o.progress = false;
    const auto records = run(o, plans);
    Driven d;
    d.vehicles = routes.size();
    double total = 0;
    for (const auto& r : records)
        if (r.travel_time() >= 0) total += r.travel_time(), ++d.arrived;
    d.mean_travel_time_s = d.arrived ? total / static_cast<double>(d.arrived) : 0.0;
    return d;
}

json driven_json(const Driven& d) {
    return {{"vehicles", d.vehicles},
            {"arrived", d.arrived},
            {"mean_travel_time_s", d.mean_travel_time_s}};
}

// The true routes of the simulation's test trips, and the share of the true routes' length
// (all splits) that the matched trips cover.
std::vector<maxent::Trip> true_test_routes(const store::Database& db, const pipeline::Network& net,
                                           const std::string& file, double& covered_share) {
    const auto& g = net.graph;
    const auto traces = db.traces(0, false);  // their names and true routes suffice
    std::map<std::int64_t, std::vector<std::string>> matched_edges;
    for (const auto& t : db.trips(net.fingerprint))
        if (t.trace_id)
            matched_edges[t.trace_id].insert(matched_edges[t.trace_id].end(), t.edges.begin(),
                                             t.edges.end());
    double true_length = 0, covered = 0;
    std::vector<maxent::Trip> test;
    for (const auto& t : traces) {
        if (t.file != file || t.truth_edges.empty()) continue;
        const auto truth = pipeline::edge_indices(g, t.truth_edges);
        const auto& got = matched_edges[t.id];
        for (std::size_t i = 0; i < truth.size(); ++i) {
            const double len = g.length_m(truth[i]);
            true_length += len;
            if (std::find(got.begin(), got.end(), t.truth_edges[i]) != got.end()) covered += len;
        }
        if (pipeline::hash_split(pipeline::trace_source(t), 0, true) == "test")
            test.push_back({truth});
    }
    covered_share = true_length > 0 ? covered / true_length : 0.0;
    return test;
}

// What the test trips are evaluated and driven with: the learned and the true weights on the
// trained features (with the move cost the training charged), and the fastest routes.
struct TestModels {
    TestModels(const graph::RoadGraph& g, const ValidationReport& r)
        : features(maxent::model_features(g, r.features, r.training.move_cost)),
          learned(Eigen::Map<const Eigen::VectorXd>(r.learned.data(),
                                                    static_cast<Eigen::Index>(r.learned.size()))),
          truth(Eigen::Map<const Eigen::VectorXd>(r.truth.data(),
                                                  static_cast<Eigen::Index>(r.truth.size()))),
          learned_model(g, features, learned),
          true_model(g, features, truth),
          fastest(predict::one_feature_model(g, "travel_time")) {}
    graph::FeatureMatrices features;
    Eigen::VectorXd learned, truth;
    predict::RouteModel learned_model, true_model, fastest;
};

// Routes, NLL and destinations of the test trips under the learned and the true weights.
void evaluate_on_test(const store::Database& db, const pipeline::Network& net,
                      const std::vector<maxent::Trip>& test, const TestModels& m,
                      ValidationReport& r) {
    const auto& g = net.graph;
    r.routes = {
        predict::evaluate_routes(g, "learned", predict::most_likely_routes(m.learned_model), test),
        predict::evaluate_routes(g, "true_profile", predict::most_likely_routes(m.true_model),
                                 test),
        predict::evaluate_routes(g, "shortest_time", predict::most_likely_routes(m.fastest), test)};
    // NLL through the likelihood: one factorisation for all test trips.
    const maxent::Likelihood test_likelihood(g, m.features, test);
    const double n_test = static_cast<double>(test.size());
    r.routes[0].nll_per_trip = test_likelihood.evaluate(m.learned).nll / n_test;
    r.routes[1].nll_per_trip = test_likelihood.evaluate(m.truth).nll / n_test;
    const auto prior = pipeline::prior_from_log(db, net);
    try {
        predict::DestinationPredictor predictor(g, m.learned_model.path_sums(), prior);
        r.destinations = predict::evaluate_destinations(g, predictor, prior, test, {0.5});
        for (auto& d : r.destinations)
            if (d.method == "model") d.method = "learned";
    } catch (const std::runtime_error& e) {  // a model whose Z diverges (no move cost)
        r.destinations_error = e.what();
        std::cerr << "destinations not evaluated: " << e.what() << "\n";
    }
}

// Drives the test trips' demonstrations, learned and shortest-time routes in SUMO.
void drive_test_routes(const pipeline::Network& net, const std::vector<maxent::Trip>& test,
                       const SimulationPlan& plan, const TestModels& m, ValidationReport& r) {
    std::cerr << "driving the demonstrations, the learned and the shortest-time routes of the "
                 "test trips in SUMO ...\n";
    std::vector<std::vector<EdgeIndex>> demos, by_model, by_time;
    for (const auto& t : test) {
        const EdgeIndex from = t.edges.front(), to = t.edges.back();
        const auto a = m.learned_model.most_likely(from, to);
        const auto b = m.fastest.most_likely(from, to);
        if (!a || !b) continue;
        demos.push_back(t.edges), by_model.push_back(a->edges), by_time.push_back(b->edges);
    }
    // the test vehicles keep their share of the original departures' spacing
    const double every = plan.depart_every_s * static_cast<double>(plan.vehicles) /
                         static_cast<double>(std::max<std::size_t>(1, demos.size()));
    r.driven_demonstrations = drive(net, demos, every, plan.seed);
    r.driven_learned = drive(net, by_model, every, plan.seed);
    r.driven_shortest_time = drive(net, by_time, every, plan.seed);
}

}  // namespace

json SimulationReport::to_json() const {
    return {{"file", file.path},        {"vehicles", vehicles},
            {"traces_stored", stored},  {"not_arrived", not_arrived},
            {"teleported", teleported}, {"already_stored", already_stored}};
}

SimulationReport simulate_into(store::Database& db, const pipeline::Network& net,
                               const pipeline::Profile& p, const SimulationPlan& o) {
    SimulationReport s;
    s.file = simulation_file(net, p, o);
    s.vehicles = o.vehicles;
    if (db.has_trace_file(s.file.content_hash)) {
        std::cerr << "this simulation is stored already (" << s.file.path << ")\n";
        s.already_stored = true;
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
    const auto& g = net.graph;
    const auto routes = maxent::sample_trips(
        g, maxent::model_features(g, p.features, maxent::convergent_move_cost(g)), p.theta(), so);
    std::vector<VehiclePlan> plans;
    for (std::size_t i = 0; i < routes.size(); ++i)
        plans.push_back({"veh" + std::to_string(i), pipeline::edge_ids(g, routes[i].edges),
                         static_cast<double>(i) * o.depart_every_s});
    std::cerr << "simulating " << plans.size() << " vehicles in SUMO ...\n";
    SimulationOptions sim_options;
    sim_options.net = net.path;
    sim_options.seed = o.seed;
    sim_options.noise = o.noise;
    std::vector<store::TraceRow> rows;
    for (const auto& r : run(sim_options, plans)) {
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
        row.points = r.trace;
        row.truth_edges = r.driven;
        rows.push_back(std::move(row));
    }
    db.add_trace_file(s.file, rows);
    s.stored = rows.size();
    std::cerr << "stored " << s.stored << " traces (" << s.not_arrived
              << " vehicles did not arrive, " << s.teleported << " were teleported)\n";
    return s;
}

std::vector<std::string> verdict_reasons(double cosine, double dm_learned, double dm_time) {
    std::vector<std::string> reasons;
    if (cosine < 0.95) reasons.push_back("cosine(learned, true) below 0.95");
    if (dm_learned < 0.9) reasons.push_back("distance match of the learned routes below 90 %");
    if (dm_learned < dm_time + 0.05)
        reasons.push_back("learned routes not clearly closer to the drivers' than shortest time");
    return reasons;
}

ValidationReport validate(store::Database& db, const pipeline::Network& net,
                          const pipeline::Profile& p, const ValidationSettings& s) {
    const auto t0 = std::chrono::steady_clock::now();
    auto seconds = [&] {
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    };
    ValidationReport r;
    r.network = net.path;
    r.profile = p.name;
    r.noise = s.simulation.noise;
    r.simulation = simulate_into(db, net, p, s.simulation);
    r.simulation_seconds = seconds();
    r.matching = pipeline::match_stored_traces(db, net, s.matcher, s.split);
    const auto test = true_test_routes(db, net, r.simulation.file.path, r.true_length_matched);
    r.matching_seconds = seconds();

    pipeline::TrainSettings ts;
    ts.validation_history = true;  // DRT: cheap, and the figures show it
    ts.model = s.model.empty() ? "validate-" + p.name : s.model;
    ts.features = p.features;
    ts.l2 = s.l2;
    ts.max_iterations = s.max_iterations;
    ts.threads = s.threads;
    r.training = pipeline::train_into(db, net, ts);
    r.training_seconds = seconds();
    r.features = p.features;
    r.truth = p.weights;
    r.learned = r.training.model.weights;
    const Eigen::VectorXd truth = p.theta();
    const Eigen::Map<const Eigen::VectorXd> learned(r.learned.data(),
                                                    static_cast<Eigen::Index>(r.learned.size()));
    r.cosine = learned.dot(truth) / (learned.norm() * truth.norm());

    if (test.empty()) throw std::runtime_error("no test trips: simulate more vehicles");
    std::cerr << "evaluating on the true routes of " << test.size() << " test trips ...\n";
    const TestModels models(net.graph, r);
    evaluate_on_test(db, net, test, models, r);
    if (s.drive_again) drive_test_routes(net, test, s.simulation, models, r);
    r.reasons = verdict_reasons(r.cosine, r.routes[0].distance_match, r.routes[2].distance_match);
    r.reproduces_drivers = r.reasons.empty();
    r.seconds = seconds();
    return r;
}

json ValidationReport::to_json() const {
    json out = {
        {"network", network},
        {"profile", profile},
        {"noise",
         {{"sigma_m", noise.sigma_m}, {"period_s", noise.period_s}, {"dropout", noise.dropout}}}};
    out["simulation"] = simulation.to_json();
    out["simulation"]["seconds"] = simulation_seconds;
    out["matching"] = matching.to_json();
    out["matching"]["true_length_matched"] = true_length_matched;
    out["matching"]["seconds"] = matching_seconds;
    out["training"] = {{"model", training.model.name},      {"status", training.status},
                       {"iterations", training.iterations}, {"l2", training.model.l2},
                       {"trips", training.train_trips},     {"seconds", training_seconds}};
    out["weights"] = json::array();
    for (std::size_t i = 0; i < features.size(); ++i)
        out["weights"].push_back(
            {{"feature", features[i]}, {"true", truth[i]}, {"learned", learned[i]}});
    out["cosine"] = cosine;
    out["routes"] = json::array();
    for (const auto& m : routes) out["routes"].push_back(predict::to_json(m));
    out["destinations"] = json::array();
    for (const auto& d : destinations) out["destinations"].push_back(predict::to_json(d));
    if (!destinations_error.empty()) out["destinations_error"] = destinations_error;
    if (driven_demonstrations)
        out["driven"] = {{"demonstrations", driven_json(*driven_demonstrations)},
                         {"learned", driven_json(*driven_learned)},
                         {"shortest_time", driven_json(*driven_shortest_time)}};
    out["reproduces_drivers"] = reproduces_drivers;
    out["reasons"] = reasons;
    out["seconds"] = seconds;
    return out;
}

}  // namespace routepref::sim
