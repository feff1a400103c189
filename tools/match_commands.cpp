// routepref match: HMM map matching. --kubicka DIR...: benchmark tracks against their own
// maps, scored by the share of the ground-truth route's length matched. --net FILE: the
// stored traces onto a network, cut into trips at stops and gaps, trips into the trip log.
#include <sys/resource.h>

#include <chrono>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <unordered_set>

#include "graph/fingerprint.hpp"
#include "importers/kubicka.hpp"
#include "importers/map_matcher.hpp"
#include "store/database.hpp"
#include "tools/commands.hpp"
#include "tools/common.hpp"

namespace routepref::tools {

using nlohmann::json;

namespace {

double peak_rss_mb() {
    rusage ru{};
    getrusage(RUSAGE_SELF, &ru);
    return static_cast<double>(ru.ru_maxrss) / 1024.0;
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

int match_traces(const MatchOptionsCmd& o) {
    const auto g = load_graph(o.net, o.vclass);
    store::Database db(o.db);
    const auto network_id =
        db.network(o.net, graph::fingerprint(g), g.num_edges(), g.num_transitions());
    const auto traces = db.traces(network_id);
    std::cerr << traces.size() << " traces not yet matched on this network\n";
    const importers::MapMatcher matcher(g, o.matcher);
    const auto& m = o.matcher;
    const std::string params = json{
        {"sigma_m", m.sigma_m},
        {"beta_m", m.beta_m},
        {"radius_m", m.radius_m},
        {"max_candidates", m.max_candidates},
        {"route_factor", m.route_factor},
        {"route_slack_m", m.route_slack_m},
        {"max_speed_mps", m.max_speed_mps},
        {"max_outliers", m.max_outliers},
        {"max_gap_s", o.split.max_gap_s},
        {"max_stop_s", o.split.max_stop_s},
        {"stop_radius_m",
         o.split.stop_radius_m}}.dump();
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
        const std::string source = "trace:" + trace.file + "#" + trace.name;
        std::vector<std::size_t> unmatched;
        for (const auto& piece : importers::split_trips(gps, o.split)) {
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
    std::cout << out.dump(2) << "\n";
    return 0;
}

}  // namespace

int match(const MatchOptionsCmd& o) {
    if (!o.net.empty()) return match_traces(o);
    if (o.kubicka.empty()) throw std::runtime_error("match needs --net FILE or --kubicka DIR...");
    json tracks = json::array();
    double total_len = 0, total_matched = 0, total_seconds = 0;
    std::size_t total_points = 0;
    for (const auto& dir : o.kubicka) {
        const auto track = importers::read_kubicka(dir);
        const importers::MapMatcher matcher(track.graph);
        std::vector<graph::LonLat> pts;
        std::vector<double> times;
        for (const auto& p : track.points) pts.push_back({p.lon, p.lat}), times.push_back(p.t);
        const auto t0 = std::chrono::steady_clock::now();
        const auto result = matcher.match(pts, times);
        const double s =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        std::unordered_set<std::uint32_t> matched;
        for (const auto& span : result.spans)
            for (auto e : span.edges) matched.insert(e.value());
        double len = 0, ok = 0;
        for (auto e : track.route) {
            len += track.graph.length_m(e);
            if (matched.count(e.value())) ok += track.graph.length_m(e);
        }
        total_len += len, total_matched += ok, total_seconds += s, total_points += pts.size();
        tracks.push_back({{"track", track.name},
                          {"points", pts.size()},
                          {"accuracy", len > 0 ? ok / len : 1.0},
                          {"spans", result.spans.size()},
                          {"breaks", result.breaks},
                          {"unmatched_points", result.unmatched.size()},
                          {"outliers", result.outliers},
                          {"seconds", s}});
        std::cerr << track.name << ": " << std::fixed << std::setprecision(4)
                  << (len > 0 ? ok / len : 1.0) << " of " << std::setprecision(0) << len
                  << " m matched, " << pts.size() << " points\n";
    }
    const json out = {
        {"tracks", tracks},
        {"peak_rss_mb", peak_rss_mb()},
        {"overall_accuracy", total_len > 0 ? total_matched / total_len : 1.0},
        {"points", total_points},
        {"points_per_second", total_seconds > 0 ? total_points / total_seconds : 0.0}};
    if (o.json) {
        std::cout << out.dump(2) << "\n";
        return 0;
    }
    std::cout << std::left << std::setw(12) << "track" << std::right << std::setw(8) << "points"
              << std::setw(10) << "accuracy" << std::setw(8) << "spans"
              << "\n";
    for (const auto& t : tracks)
        std::cout << std::left << std::setw(12) << t["track"].get<std::string>() << std::right
                  << std::setw(8) << t["points"].get<std::size_t>() << std::setw(10)
                  << std::setprecision(4) << std::fixed << t["accuracy"].get<double>()
                  << std::setw(8) << t["spans"].get<std::size_t>() << "\n";
    std::cout << "overall accuracy " << std::setprecision(4)
              << out["overall_accuracy"].get<double>() << ", " << std::setprecision(0)
              << out["points_per_second"].get<double>() << " points/s\n";
    return 0;
}

}  // namespace routepref::tools
