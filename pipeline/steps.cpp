#include "pipeline/steps.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iomanip>
#include <iostream>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>

#include "baselines/learner.hpp"
#include "maxent/information.hpp"
#include "maxent/move_cost.hpp"
#include "maxent/sampler.hpp"
#include "maxent/trainer.hpp"
#include "pipeline/trip_log.hpp"

namespace routepref::pipeline {

using nlohmann::json;

const std::vector<std::string> kDefaultFeatures = {
    "travel_time",   "traffic_light", "class_residential", "class_living_street",
    "class_service", "turn_left",     "turn_right",        "turn_uturn"};

namespace {

std::int64_t network_id(store::Database& db, const Network& net) {
    return db.network(net.path, net.fingerprint, net.graph.num_edges(),
                      net.graph.num_transitions());
}

}  // namespace

json SampleReport::to_json() const {
    return {{"added", added}, {"source", source}, {"mean_edges_per_trip", mean_edges}};
}

SampleReport sample_into(store::Database& db, const Network& net, const Profile& p, std::size_t n,
                         std::uint64_t seed, double min_distance_m) {
    const auto& g = net.graph;
    const auto f = maxent::model_features(g, p.features, maxent::convergent_move_cost(g));
    maxent::SampleOptions so;
    so.trips = n;
    so.seed = seed;
    so.min_distance_m = min_distance_m;
    SampleReport report;
    // the network in the key: the same profile and seed on another network are other trips
    report.source = "sample:" + p.name + ":net=" + net.fingerprint +
                    ":seed=" + std::to_string(seed) + ":n=" + std::to_string(n);
    // The weights are not in the key (it names the draw, and the trips' splits hash it): the
    // profile is recorded beside it, and the same key with other weights is refused.
    const std::string profile =
        json{{"name", p.name}, {"features", p.features}, {"weights", p.weights}}.dump();
    if (db.has_source(report.source)) {
        if (const auto stored = db.sample_profile(report.source); stored && *stored != profile)
            throw std::invalid_argument("profile '" + p.name +
                                        "' was sampled on this network with seed " +
                                        std::to_string(seed) + " and " + std::to_string(n) +
                                        " trips before, with other weights (" + *stored +
                                        "); give these weights another profile name");
        std::cerr << "these trips (" << report.source << ") are already stored, nothing added\n";
        return report;
    }
    std::cerr << "sampling " << n << " trips from profile '" << p.name << "' ...\n";
    const auto trips = maxent::sample_trips(g, f, p.theta(), so);
    std::vector<store::TripRow> rows;
    double edges = 0;
    for (std::size_t i = 0; i < trips.size(); ++i) {
        store::TripRow r;
        r.edges = edge_ids(g, trips[i].edges);
        r.source = report.source;
        r.split = hash_split(report.source, i, false);
        edges += static_cast<double>(r.edges.size());
        rows.push_back(std::move(r));
    }
    db.transaction([&] {
        db.add_trips(network_id(db, net), rows);
        db.record_sample(report.source, profile);
    });
    report.added = rows.size();
    report.mean_edges = edges / std::max<double>(1, static_cast<double>(rows.size()));
    return report;
}

json SplitReport::to_json() const {
    json j = {{"by", by}, {"train", train}, {"validation", validation}, {"test", test}};
    if (validation_from) j["validation_from"] = *validation_from;
    if (test_from) j["test_from"] = *test_from;
    return j;
}

SplitReport assign_splits(store::Database& db, const Network& net, const SplitSettings& s) {
    const auto trips = db.trips(net.fingerprint);
    SplitReport report;
    report.by = s.by;
    std::vector<std::pair<std::int64_t, std::string>> splits;
    if (s.by == "hash") {
        std::map<std::string, std::size_t> seen;  // trips so far per source: the key's number
        for (const auto& t : trips)
            splits.emplace_back(t.id, hash_split(t.source, seen[t.source]++, t.trace_id != 0));
    } else if (s.by == "time") {
        if (!(s.validation >= 0 && s.test >= 0 && s.validation + s.test < 1))
            throw std::invalid_argument("split shares validation " + std::to_string(s.validation) +
                                        " and test " + std::to_string(s.test) +
                                        " leave no trips to train on");
        std::vector<std::pair<double, std::int64_t>> by_start;  // (start time, id)
        std::size_t untimed = 0;
        std::string untimed_source;
        for (const auto& t : trips) {
            if (t.times.empty()) {
                if (untimed++ == 0) untimed_source = t.source;
                continue;
            }
            by_start.emplace_back(t.times.front(), t.id);
        }
        if (untimed > 0)
            throw std::invalid_argument(
                std::to_string(untimed) + " of " + std::to_string(trips.size()) +
                " trips have no times (one from " + untimed_source +
                "): a split by time needs every trip's start; split --by hash instead");
        std::sort(by_start.begin(), by_start.end());  // ties by id: insertion order
        const auto n = by_start.size();
        const auto n_test = static_cast<std::size_t>(std::llround(s.test * n));
        const auto n_validation = static_cast<std::size_t>(std::llround(s.validation * n));
        const std::size_t n_train = n - n_test - n_validation;
        for (std::size_t k = 0; k < n; ++k) {
            const char* split = k < n_train ? "train" : k < n - n_test ? "validation" : "test";
            splits.emplace_back(by_start[k].second, split);
        }
        if (n_validation > 0) report.validation_from = by_start[n_train].first;
        if (n_test > 0) report.test_from = by_start[n - n_test].first;
    } else {
        throw std::invalid_argument("split by '" + s.by + "': expected time or hash");
    }
    for (const auto& [id, split] : splits)
        ++(split == "train"        ? report.train
           : split == "validation" ? report.validation
                                   : report.test);
    db.set_splits(splits);
    std::cerr << "trips split by " << s.by << ": " << report.train << " train, "
              << report.validation << " validation, " << report.test << " test\n";
    return report;
}

json MatchReport::to_json() const {
    return {{"traces", traces},
            {"trips", trips},
            {"points", points},
            {"matched_points", matched_points},
            {"unmatched_points", unmatched_points},
            {"outside_points", outside_points},
            {"breaks", breaks},
            {"outliers", outliers},
            {"single_edge_spans", single_edge_spans},
            {"mean_confidence", mean_confidence},
            {"points_per_second", points_per_second},
            {"peak_rss_mb", peak_rss_mb}};
}

namespace {

// The parameters stored with each match: what it takes to repeat it.
std::string matcher_parameters(const matching::MatchOptions& m,
                               const importers::SplitOptions& split) {
    return json{{"sigma_m", m.sigma_m},
                {"beta_m", m.beta_m},
                {"radius_m", m.radius_m},
                {"max_candidates", m.max_candidates},
                {"route_factor", m.route_factor},
                {"route_slack_m", m.route_slack_m},
                {"max_route_speed_mps", m.max_route_speed_mps},
                {"uturn_penalty_m", m.uturn_penalty_m},
                {"min_move_m", m.min_move_m},
                {"max_loop_m", m.max_loop_m},
                {"max_speed_mps", m.max_speed_mps},
                {"max_outliers", m.max_outliers},
                {"max_gap_s", split.max_gap_s},
                {"max_stop_s", split.max_stop_s},
                {"stop_radius_m", split.stop_radius_m}}
        .dump();
}

// Consecutive point numbers as inclusive [first, last] ranges.
std::vector<std::pair<std::size_t, std::size_t>> ranges(const std::vector<std::size_t>& points) {
    std::vector<std::pair<std::size_t, std::size_t>> out;
    for (auto p : points)
        if (!out.empty() && out.back().second + 1 == p)
            out.back().second = p;
        else
            out.emplace_back(p, p);
    return out;
}

// One stored trace cut into trips and matched; adds its counts to `report`.
store::MatchRow match_trace(const graph::RoadGraph& g, const matching::MapMatcher& matcher,
                            const store::TraceRow& trace, const importers::SplitOptions& split,
                            MatchReport& report, double& seconds, double& confidence) {
    const auto& gps = trace.points;
    store::MatchRow row;
    row.trace_id = trace.id;
    const std::string source = trace_source(trace);
    std::vector<std::size_t> unmatched, outside;
    for (const auto& piece : importers::split_trips(gps, split)) {
        const std::span<const graph::GpsPoint> points(gps.data() + piece.first,
                                                      piece.last - piece.first + 1);
        const auto t0 = std::chrono::steady_clock::now();
        const auto result = matcher.match(points);
        seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        report.points += points.size();
        for (auto u : result.unmatched) unmatched.push_back(piece.first + u);
        for (auto u : result.outside) outside.push_back(piece.first + u);
        row.breaks += result.breaks, row.outliers += result.outliers;
        for (const auto& span : result.spans) {
            // the fixes the span covers, those skipped as near no road or outliers aside
            report.matched_points +=
                span.last_point - span.first_point + 1 -
                static_cast<std::size_t>(std::count_if(
                    result.unmatched.begin(), result.unmatched.end(),
                    [&](std::size_t u) { return span.first_point < u && u < span.last_point; }));
            if (span.edges.size() < 2) {  // no route choice to learn from
                ++report.single_edge_spans;
                continue;
            }
            store::TripRow trip;
            for (const auto& te : matching::edge_times(g, span, points)) {
                trip.edges.push_back(g.edge_id(te.edge));
                trip.times.push_back(te.entry);
                trip.exit_times.push_back(te.exit);
            }
            trip.source = source;
            trip.split = hash_split(source, 0, true);
            trip.first_point = piece.first + span.first_point;
            trip.last_point = piece.first + span.last_point;
            trip.confidence = span.confidence;
            confidence += span.confidence;
            row.trips.push_back(std::move(trip));
        }
    }
    report.unmatched_points += unmatched.size();
    report.outside_points += outside.size();
    // stored: every point on no trip, beyond the map or not
    unmatched.insert(unmatched.end(), outside.begin(), outside.end());
    std::sort(unmatched.begin(), unmatched.end());
    row.unmatched = ranges(unmatched);
    report.trips += row.trips.size(), report.breaks += row.breaks, report.outliers += row.outliers;
    return row;
}

}  // namespace

MatchReport match_stored_traces(store::Database& db, const Network& net,
                                const matching::MatchOptions& m,
                                const importers::SplitOptions& split) {
    const auto id = network_id(db, net);
    const auto traces = db.traces(id);
    std::cerr << traces.size() << " traces not yet matched on this network\n";
    const matching::MapMatcher matcher(net.graph, m);
    const std::string params = matcher_parameters(m, split);
    MatchReport report;
    report.traces = traces.size();
    std::vector<store::MatchRow> matches;
    double confidence = 0, seconds = 0;
    for (std::size_t k = 0; k < traces.size(); ++k) {
        matches.push_back(
            match_trace(net.graph, matcher, traces[k], split, report, seconds, confidence));
        matches.back().matcher_json = params;
        if ((k + 1) % std::max<std::size_t>(1, traces.size() / 20) == 0 || k + 1 == traces.size())
            std::cerr << "matched " << k + 1 << "/" << traces.size() << " traces, " << report.trips
                      << " trips\n";
    }
    db.add_matches(id, matches);
    report.mean_confidence = report.trips ? confidence / static_cast<double>(report.trips) : 0.0;
    report.points_per_second = seconds > 0 ? static_cast<double>(report.points) / seconds : 0.0;
    report.peak_rss_mb = peak_rss_mb();
    return report;
}

json TrainReport::to_json() const {
    json errors = json::array();
    for (double se : standard_errors)
        errors.push_back(std::isfinite(se) ? json(se) : json(nullptr));
    json grid = json::array();
    for (const auto& [l, nll] : l2_grid)
        grid.push_back({{"l2", l}, {"validation_nll_per_trip", nll}});
    json runs = json::array();
    for (const auto& [l, records] : history) {
        json loss = json::array(), gradient = json::array(), validation = json::array();
        for (const auto& r : records) {
            loss.push_back(r.loss);
            gradient.push_back(r.gradient_norm);
            validation.push_back(std::isfinite(r.validation_nll) ? json(r.validation_nll)
                                                                 : json(nullptr));
        }
        runs.push_back({{"l2", l},
                        {"loss", loss},
                        {"gradient_norm", gradient},
                        {"validation_nll_per_trip", validation}});
    }
    return {{"status", status},
            {"message", message},
            {"iterations", iterations},
            {"evaluations", evaluations},
            {"seconds", seconds},
            {"train_trips", train_trips},
            {"validation_trips", validation_trips},
            {"train_nll_per_trip", train_nll_per_trip},
            {"validation_nll_per_trip",
             validation_nll_per_trip ? json(*validation_nll_per_trip) : json(nullptr)},
            {"projected_gradient_norm", projected_gradient_norm},
            {"move_cost", move_cost},
            {"l2_grid", grid},
            {"standard_errors", errors},
            {"history", runs},
            {"learner_report", learner_report}};
}

namespace {

json history_json(const std::vector<maxent::IterationRecord>& records) {
    json history = json::array();
    for (const auto& h : records)
        history.push_back(
            {h.loss, h.gradient_norm,
             std::isfinite(h.validation_nll) ? json(h.validation_nll) : json(nullptr)});
    return history;
}

json result_json(const maxent::TrainResult& r) {
    const json history = history_json(r.history);
    return {{"status", maxent::to_string(r.status)},
            {"message", r.message},
            {"theta", std::vector<double>(r.theta.data(), r.theta.data() + r.theta.size())},
            {"iterations", r.iterations},
            {"evaluations", r.evaluations},
            {"loss", r.loss},
            {"nll_per_trip", r.nll_per_trip},
            {"projected_gradient_norm", r.projected_gradient_norm},
            {"seconds", r.seconds},
            {"history", history}};
}

std::vector<maxent::IterationRecord> history_of(const json& j) {
    std::vector<maxent::IterationRecord> out;
    for (const auto& h : j)
        out.push_back({h.at(0).get<double>(), h.at(1).get<double>(),
                       h.at(2).is_number() ? h.at(2).get<double>() : NAN});
    return out;
}

Eigen::VectorXd vector_of(const json& j) {
    const auto v = j.get<std::vector<double>>();
    return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

maxent::TrainStatus status_of(const std::string& s) {
    for (auto t : {maxent::TrainStatus::converged, maxent::TrainStatus::iteration_limit,
                   maxent::TrainStatus::line_search_failed})
        if (maxent::to_string(t) == s) return t;
    return maxent::TrainStatus::numerical_problem;
}

}  // namespace

maxent::L2Checkpoint read_checkpoint(const std::string& path, const json& key) {
    maxent::L2Checkpoint c;
    std::ifstream in(path);
    if (!in) return c;  // none yet: a fresh run
    json j;
    try {
        j = json::parse(in);
    } catch (const json::exception& e) {
        throw std::runtime_error(path + ": not a checkpoint (" + e.what() + ")");
    }
    if (j.value("run", json()) != key)
        throw std::runtime_error(path + ": a checkpoint of another training run (" +
                                 j.value("run", json()).dump() + "); remove it or name another");
    for (const auto& f : j.at("finished")) {
        maxent::TrainResult r;
        r.status = status_of(f.at("status").get<std::string>());
        r.message = f.at("message").get<std::string>();
        r.theta = vector_of(f.at("theta"));
        r.iterations = f.at("iterations").get<int>();
        r.evaluations = f.at("evaluations").get<int>();
        r.loss = f.at("loss").get<double>();
        r.nll_per_trip = f.at("nll_per_trip").get<double>();
        r.projected_gradient_norm = f.at("projected_gradient_norm").is_number()
                                        ? f.at("projected_gradient_norm").get<double>()
                                        : NAN;
        r.seconds = f.at("seconds").get<double>();
        r.history = history_of(f.at("history"));
        c.finished.push_back(std::move(r));
    }
    if (!j.at("current").empty()) c.current = vector_of(j.at("current"));
    c.current_history = history_of(j.at("current_history"));
    return c;
}

void write_checkpoint(const std::string& path, const json& key, const maxent::L2Checkpoint& c) {
    json finished = json::array();
    for (const auto& r : c.finished) finished.push_back(result_json(r));
    const json current_history = history_json(c.current_history);
    const json j = {
        {"run", key},
        {"finished", finished},
        {"current", std::vector<double>(c.current.data(), c.current.data() + c.current.size())},
        {"current_history", current_history}};
    // written whole, then renamed over the last one: a crash leaves one or the other
    const std::string tmp = path + ".tmp";
    {
        std::ofstream out(tmp);
        out << j.dump() << "\n";
        if (!out) throw std::runtime_error(tmp + ": cannot write the checkpoint");
    }
    std::filesystem::rename(tmp, path);
}

namespace {

// A model row of weights theta on `names`, trained on net (every learner's; the rest is its own).
store::ModelRow new_model(const Network& net, const std::string& name,
                          const std::vector<std::string>& names, const Eigen::VectorXd& theta) {
    store::ModelRow m;
    m.name = name;
    m.network_fingerprint = net.fingerprint;
    m.network_path = net.path;
    m.vclass = net.vclass;
    m.features = names;
    m.weights.assign(theta.data(), theta.data() + theta.size());
    return m;
}

// train_into for the learners of baselines/: one run on the train split, no λ grid.
TrainReport train_baseline(store::Database& db, const Network& net, const TrainSettings& s,
                           const TrainRun& run, const graph::FeatureMatrices& f,
                           const std::vector<maxent::Trip>& train_trips,
                           const std::vector<maxent::Trip>& validation_trips, TrainReport report) {
    const auto start = std::chrono::steady_clock::now();
    const baselines::Problem problem{net.graph, f, train_trips, s.threads, run.progress, 1};
    const auto learned = baselines::learn(s.learner, problem);
    report.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    report.status = "finished";
    report.train_nll_per_trip = report.projected_gradient_norm =
        std::numeric_limits<double>::quiet_NaN();  // MaxEnt's measures: null in the metrics
    report.train_trips = train_trips.size();
    report.validation_trips = validation_trips.size();
    if (!baselines::uses_move_cost(s.learner)) report.move_cost = 0;
    report.learner_report = learned.report;

    store::ModelRow m = new_model(net, s.model, f.names, learned.theta);
    m.learner = s.learner;
    m.parameters_json = learned.parameters.dump();
    m.metrics_json = report.to_json().dump();
    if (run.save) {
        db.save_model(m);
        report.model = *db.model(s.model);
    } else {
        report.model = m;
    }
    return report;
}

}  // namespace

TrainReport train_into(store::Database& db, const Network& net, const TrainSettings& s,
                       const TrainRun& run) {
    const auto& g = net.graph;
    const auto& names = s.features.empty() ? kDefaultFeatures : s.features;
    baselines::check_learner(s.learner);
    TrainReport report;
    report.move_cost = maxent::convergent_move_cost(g);
    const auto f = maxent::model_features(g, names, report.move_cost);
    const auto read_start = std::chrono::steady_clock::now();
    auto announce = [&](std::size_t train, std::size_t validation) {
        if (train == 0)
            throw std::runtime_error(
                "no training trips for this network in the database (run "
                "`routepref trips import` or `routepref sample` first)");
        if (!run.progress) return;
        const std::chrono::duration<double> read = std::chrono::steady_clock::now() - read_start;
        std::ostringstream seconds;  // (not on the progress stream: its format stays as it was)
        seconds << std::fixed << std::setprecision(2) << read.count();
        *run.progress << "training '" << s.model << "' on " << train << " trips (" << validation
                      << " for validation, read in " << seconds.str() << " s), features: ";
        for (const auto& n : names) *run.progress << n << " ";
        *run.progress << "\n";
    };
    if (s.learner != "maxent") {  // the baselines learn from whole paths
        const auto train_trips = to_demonstrations(g, db.trips(net.fingerprint, "train"));
        const auto validation_trips = to_demonstrations(g, db.trips(net.fingerprint, "validation"));
        announce(train_trips.size(), validation_trips.size());
        return train_baseline(db, net, s, run, f, train_trips, validation_trips, std::move(report));
    }
    // MaxEnt needs only the trips' summaries: in a team, each process reads its share
    std::size_t num_train = 0, num_validation = 0;
    std::vector<maxent::Likelihood> likelihoods;
    {  // the likelihoods keep what they need of the summaries
        const auto train =
            summarised_demonstrations(db, net, "train", f, run.team, &report.trips_read_by_process);
        const auto validation = summarised_demonstrations(db, net, "validation", f, run.team);
        num_train = train.size(), num_validation = validation.size();
        announce(num_train, num_validation);
        const std::vector<const std::vector<maxent::TripSummary>*> sets{&train, &validation};
        likelihoods = maxent::Likelihood::several(g, f, sets, run.team, s.threads);
    }
    const maxent::Likelihood& train_lik = likelihoods[0];
    const maxent::Likelihood& validation_lik = likelihoods[1];

    maxent::TrainOptions to;
    to.max_iterations = s.max_iterations;
    to.threads = s.threads;
    to.progress = run.progress;
    to.evaluator = run.evaluator;
    if (s.validation_history && num_validation > 0)
        to.validation = [&](const Eigen::VectorXd& theta) {
            const auto v = maxent::evaluate(validation_lik, theta, to);
            return v.nll / static_cast<double>(std::max<std::size_t>(v.trips, 1));
        };
    // one λ given (or nothing to choose it on), else the grid; a checkpoint names the run
    const bool chosen = !s.l2 && num_validation > 0;
    const std::vector<double> grid =
        chosen ? std::vector<double>{0.0, 0.1, 1.0, 10.0} : std::vector<double>{s.l2.value_or(0.0)};
    maxent::L2Checkpoint resume;
    std::function<void(const maxent::L2Checkpoint&)> save;
    if (!s.checkpoint.empty()) {
        const json key = {{"model", s.model},
                          {"network_fingerprint", net.fingerprint},
                          {"features", names},
                          {"l2_grid", grid}};
        resume = read_checkpoint(s.checkpoint, key);
        if (run.progress && (!resume.finished.empty() || resume.current.size()))
            *run.progress << "resuming from " << s.checkpoint << ": " << resume.finished.size()
                          << " of " << grid.size() << " λ finished, "
                          << resume.current_history.size() << " iterations into the next\n";
        if (run.save)
            save = [&s, key](const maxent::L2Checkpoint& c) {
                write_checkpoint(s.checkpoint, key, c);
            };
    }
    const auto sel = maxent::select_l2(train_lik, validation_lik, grid, to, resume, save);
    const double l2 = sel.l2;
    const maxent::TrainResult& result = sel.result;
    if (chosen) report.l2_grid = sel.grid;
    for (std::size_t i = 0; i < sel.grid.size(); ++i)
        report.history.emplace_back(sel.grid[i].first, sel.histories[i]);
    if (result.status == maxent::TrainStatus::numerical_problem)
        throw std::runtime_error("training failed: " + result.message);
    report.status = maxent::to_string(result.status);
    report.message = result.message;
    report.iterations = result.iterations;
    report.evaluations = result.evaluations;
    report.seconds = result.seconds;
    report.train_trips = num_train;
    report.validation_trips = num_validation;
    report.train_nll_per_trip = result.nll_per_trip;
    // select_l2 evaluated the validation trips at the result already
    if (num_validation > 0) report.validation_nll_per_trip = sel.validation_nll;
    report.projected_gradient_norm = result.projected_gradient_norm;
    if (run.progress)
        *run.progress << "standard errors: the observed information at the estimate ("
                      << 2 * result.theta.size() << " evaluations) ...\n";
    try {
        const Eigen::VectorXd se = maxent::standard_errors(
            maxent::observed_information(train_lik, result.theta, s.threads, run.evaluator), l2);
        report.standard_errors.assign(se.data(), se.data() + se.size());
    } catch (const std::runtime_error& e) {  // the model is saved all the same, without them
        report.standard_errors.assign(static_cast<std::size_t>(result.theta.size()),
                                      std::numeric_limits<double>::quiet_NaN());
        if (run.progress) *run.progress << "warning: no standard errors: " << e.what() << "\n";
    }

    store::ModelRow m = new_model(net, s.model, names, result.theta);
    m.l2 = l2;
    m.metrics_json = report.to_json().dump();
    if (!run.save) {
        report.model = m;
        return report;
    }
    db.save_model(m);
    if (!s.checkpoint.empty()) std::filesystem::remove(s.checkpoint);  // the model has it all
    if (result.status != maxent::TrainStatus::converged && run.progress)
        *run.progress << "warning: training did not converge (" << report.status << ": "
                      << result.message << "); the model was saved with that status\n";
    report.model = *db.model(s.model);
    return report;
}

}  // namespace routepref::pipeline
