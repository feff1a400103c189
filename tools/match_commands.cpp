// routepref match: HMM map matching. --kubicka DIR...: benchmark tracks against their own
// maps, scored by the share of the ground-truth route's length matched. --net FILE: the
// stored traces onto a network, cut into trips at stops and gaps, trips into the trip log.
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
#include "tools/pipeline.hpp"

namespace routepref::tools {

using nlohmann::json;

int match(const MatchOptionsCmd& o) {
    if (!o.net.empty()) {
        const auto g = load_graph(o.net, o.vclass);
        store::Database db(o.db);
        std::cout << match_stored_traces(db, g, o.net, o.matcher, o.split).dump(2) << "\n";
        return 0;
    }
    if (o.kubicka.empty()) throw std::runtime_error("match needs --net FILE or --kubicka DIR...");
    json tracks = json::array();
    double total_len = 0, total_matched = 0, total_seconds = 0;
    std::size_t total_points = 0;
    for (const auto& dir : o.kubicka) {
        const auto track = importers::read_kubicka(dir);
        const importers::MapMatcher matcher(track.graph, o.matcher);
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
