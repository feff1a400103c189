#include "tools/pipeline.hpp"

#include <algorithm>
#include <chrono>
#include <iostream>

#include "graph/features.hpp"
#include "graph/fingerprint.hpp"
#include "maxent/move_cost.hpp"
#include "maxent/sampler.hpp"
#include "maxent/trainer.hpp"

namespace routepref::tools {

using graph::EdgeIndex;
using nlohmann::json;

std::uint64_t content_hash(std::string_view bytes) {
    std::uint64_t h = 14695981039346656037ull;
    for (unsigned char c : bytes) h = (h ^ c) * 1099511628211ull;
    return h;
}

const std::vector<std::string> kDefaultFeatures = {
    "travel_time",   "traffic_light", "class_residential", "class_living_street",
    "class_service", "turn_left",     "turn_right",        "turn_uturn"};

std::vector<std::string> edge_ids(const graph::RoadGraph& g,
                                  const std::vector<std::uint32_t>& edges) {
    std::vector<std::string> ids;
    ids.reserve(edges.size());
    for (auto e : edges) ids.push_back(g.edge_id(EdgeIndex(e)));
    return ids;
}

std::vector<maxent::Trip> to_trips(const graph::RoadGraph& g,
                                   const std::vector<store::TripRow>& rows) {
    std::vector<maxent::Trip> trips;
    trips.reserve(rows.size());
    for (const auto& r : rows) {
        auto edges = edge_indices(g, r.edges);
        // MaxEnt trips end on first arrival at their destination: one that reaches its last
        // edge earlier and loops back to it is cut at that first arrival.
        edges.erase(std::find(edges.begin(), edges.end(), edges.back()) + 1, edges.end());
        trips.push_back({std::move(edges)});
    }
    return trips;
}

SampleSummary sample_into(store::Database& db, const graph::RoadGraph& g, const std::string& net,
                          const Profile& p, std::size_t n, std::uint64_t seed,
                          double min_distance) {
    const auto f = maxent::model_features(g, p.features, maxent::convergent_move_cost(g));
    maxent::SampleOptions so;
    so.trips = n;
    so.seed = seed;
    so.min_distance_m = min_distance;
    SampleSummary summary;
    summary.source =
        "sample:" + p.name + ":seed=" + std::to_string(seed) + ":n=" + std::to_string(n);
    if (db.has_source(summary.source)) {
        std::cerr << "these trips (" << summary.source << ") are already stored, nothing added\n";
        return summary;
    }
    std::cerr << "sampling " << n << " trips from profile '" << p.name << "' ...\n";
    const auto trips =
        maxent::sample_trips(g, f,
                             Eigen::Map<const Eigen::VectorXd>(
                                 p.weights.data(), static_cast<Eigen::Index>(p.weights.size())),
                             so);
    std::vector<store::TripRow> rows;
    double edges = 0;
    for (std::size_t i = 0; i < trips.size(); ++i) {
        store::TripRow r;
        r.edges = edge_ids(g, trips[i].edges);
        r.source = summary.source;
        r.split = store::split_for(summary.source + "#" + std::to_string(i));
        edges += static_cast<double>(r.edges.size());
        rows.push_back(std::move(r));
    }
    db.add_trips(db.network(net, graph::fingerprint(g), g.num_edges(), g.num_transitions()), rows);
    summary.added = rows.size();
    summary.mean_edges = edges / std::max<double>(1, static_cast<double>(rows.size()));
    return summary;
}

store::ModelRow train_into(store::Database& db, const graph::RoadGraph& g, const std::string& net,
                           const std::string& name, const std::vector<std::string>& names,
                           std::optional<double> l2_given, int max_iterations, int threads) {
    const double move_cost = maxent::convergent_move_cost(g);
    const auto f = maxent::model_features(g, names, move_cost);
    const std::string fp = graph::fingerprint(g);
    const auto train_trips = to_trips(g, db.trips(fp, "train"));
    const auto validation_trips = to_trips(g, db.trips(fp, "validation"));
    if (train_trips.empty())
        throw std::runtime_error(
            "no training trips for this network in the database (run "
            "`routepref trips import` or `routepref sample` first)");
    std::cerr << "training '" << name << "' on " << train_trips.size() << " trips ("
              << validation_trips.size() << " for validation), features: ";
    for (const auto& n : names) std::cerr << n << " ";
    std::cerr << "\n";
    const maxent::Likelihood train_lik(g, f, train_trips);
    const maxent::Likelihood validation_lik(g, f, validation_trips);

    maxent::TrainOptions to;
    to.max_iterations = max_iterations;
    to.threads = threads;
    to.progress = &std::cerr;
    maxent::TrainResult result;
    double l2 = 0;
    json grid = json::array();
    if (l2_given || validation_trips.empty()) {
        to.l2 = l2 = l2_given.value_or(0.0);
        result = maxent::train(train_lik, to);
    } else {
        const auto sel = maxent::select_l2(train_lik, validation_lik, {0.0, 0.1, 1.0, 10.0}, to);
        l2 = sel.l2;
        result = sel.result;
        for (const auto& [l, nll] : sel.grid)
            grid.push_back({{"l2", l}, {"validation_nll_per_trip", nll}});
    }
    if (result.status == maxent::TrainStatus::numerical_problem)
        throw std::runtime_error("training failed: " + result.message);
    const auto v = validation_lik.evaluate(result.theta, threads);
    json metrics = {{"status", maxent::to_string(result.status)},
                    {"message", result.message},
                    {"iterations", result.iterations},
                    {"evaluations", result.evaluations},
                    {"seconds", result.seconds},
                    {"train_trips", train_trips.size()},
                    {"validation_trips", validation_trips.size()},
                    {"train_nll_per_trip", result.nll_per_trip},
                    {"validation_nll_per_trip",
                     v.trips ? json(v.nll / static_cast<double>(v.trips)) : json(nullptr)},
                    {"projected_gradient_norm", result.projected_gradient_norm},
                    {"move_cost", move_cost},
                    {"l2_grid", grid}};
    store::ModelRow m;
    m.name = name;
    m.network_fingerprint = fp;
    m.network_path = net;
    m.features = names;
    m.weights.assign(result.theta.data(), result.theta.data() + result.theta.size());
    m.l2 = l2;
    m.metrics_json = metrics.dump();
    db.save_model(m);
    if (result.status != maxent::TrainStatus::converged)
        std::cerr << "warning: training did not converge (" << maxent::to_string(result.status)
                  << ": " << result.message << "); the model was saved with that status\n";
    return *db.model(name);
}

predict::DestinationPrior prior_from_log(const store::Database& db, const graph::RoadGraph& g) {
    std::vector<double> counts(g.num_edges(), 0.0);
    for (const auto& row : db.trips(graph::fingerprint(g), "train"))
        if (auto e = g.find_edge(row.edges.back())) counts[e->value()] += 1;
    return predict::DestinationPrior::from_counts(counts);
}

std::string trace_source(const store::TraceRow& trace) {
    return "trace:" + trace.file + "#" + trace.name;
}

namespace {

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

}  // namespace

json match_stored_traces(store::Database& db, const graph::RoadGraph& g, const std::string& net,
                         const importers::MatchOptions& m, const importers::SplitOptions& split) {
    const auto network_id =
        db.network(net, graph::fingerprint(g), g.num_edges(), g.num_transitions());
    const auto traces = db.traces(network_id);
    std::cerr << traces.size() << " traces not yet matched on this network\n";
    const importers::MapMatcher matcher(g, m);
    const std::string params = json{
        {"sigma_m", m.sigma_m},
        {"beta_m", m.beta_m},
        {"radius_m", m.radius_m},
        {"max_candidates", m.max_candidates},
        {"route_factor", m.route_factor},
        {"route_slack_m", m.route_slack_m},
        {"uturn_penalty_m", m.uturn_penalty_m},
        {"min_move_m", m.min_move_m},
        {"max_loop_m", m.max_loop_m},
        {"max_speed_mps", m.max_speed_mps},
        {"max_outliers", m.max_outliers},
        {"max_gap_s", split.max_gap_s},
        {"max_stop_s", split.max_stop_s},
        {"stop_radius_m",
         split.stop_radius_m}}.dump();
    std::vector<store::MatchRow> matches;
    std::size_t points = 0, matched_points = 0, unmatched_points = 0, trips = 0, breaks = 0,
                outliers = 0, short_spans = 0;
    double confidence = 0, seconds = 0;
    for (std::size_t k = 0; k < traces.size(); ++k) {
        const auto& trace = traces[k];
        std::vector<importers::GpsPoint> gps;
        for (const auto& p : trace.points) gps.push_back({p.lon, p.lat, p.t});
        store::MatchRow row;
        row.trace_id = trace.id;
        row.matcher_json = params;
        const std::string source = trace_source(trace);
        std::vector<std::size_t> unmatched;
        for (const auto& piece : importers::split_trips(gps, split)) {
            std::vector<graph::LonLat> lonlat;
            std::vector<double> times;
            for (std::size_t i = piece.first; i <= piece.last; ++i)
                lonlat.push_back({gps[i].lon, gps[i].lat}), times.push_back(gps[i].t);
            const auto t0 = std::chrono::steady_clock::now();
            const auto result = matcher.match(lonlat, times);
            seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            points += lonlat.size();
            for (auto u : result.unmatched) unmatched.push_back(piece.first + u);
            row.breaks += result.breaks, row.outliers += result.outliers;
            for (const auto& span : result.spans) {
                matched_points += span.points.size();
                if (span.edges.size() < 2) {  // no route choice to learn from
                    ++short_spans;
                    continue;
                }
                store::TripRow trip;
                for (const auto& te : importers::edge_times(g, span, times)) {
                    trip.edges.push_back(g.edge_id(te.edge));
                    trip.times.push_back(te.entry);
                    trip.exit_times.push_back(te.exit);
                }
                trip.source = source;
                trip.split = store::split_for(source);  // all trips of a trace share a split
                trip.first_point = piece.first + span.first_point;
                trip.last_point = piece.first + span.last_point;
                trip.confidence = span.confidence;
                confidence += span.confidence;
                row.trips.push_back(std::move(trip));
            }
        }
        unmatched_points += unmatched.size();
        row.unmatched = ranges(unmatched);
        trips += row.trips.size(), breaks += row.breaks, outliers += row.outliers;
        matches.push_back(std::move(row));
        if ((k + 1) % std::max<std::size_t>(1, traces.size() / 20) == 0 || k + 1 == traces.size())
            std::cerr << "matched " << k + 1 << "/" << traces.size() << " traces, " << trips
                      << " trips\n";
    }
    db.add_matches(network_id, matches);
    const json out = {
        {"traces", traces.size()},
        {"trips", trips},
        {"points", points},
        {"matched_points", matched_points},
        {"unmatched_points", unmatched_points},
        {"breaks", breaks},
        {"outliers", outliers},
        {"single_edge_spans", short_spans},
        {"mean_confidence", trips ? confidence / static_cast<double>(trips) : 0.0},
        {"points_per_second", seconds > 0 ? static_cast<double>(points) / seconds : 0.0},
        {"peak_rss_mb", peak_rss_mb()}};
    return out;
}

}  // namespace routepref::tools
