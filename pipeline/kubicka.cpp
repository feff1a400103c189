#include "pipeline/kubicka.hpp"

#include <chrono>
#include <iomanip>
#include <iostream>
#include <unordered_set>

#include "importers/kubicka.hpp"
#include "pipeline/network.hpp"

namespace routepref::pipeline {

using nlohmann::json;

namespace {

TrackAccuracy match_track(const std::string& folder, const matching::MatchOptions& options) {
    const auto track = importers::read_kubicka(folder);
    const matching::MapMatcher matcher(track.graph, options);
    const auto& pts = track.points;
    const auto t0 = std::chrono::steady_clock::now();
    const auto result = matcher.match(pts);
    TrackAccuracy a;
    a.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::unordered_set<std::uint32_t> matched;
    for (const auto& span : result.spans)
        for (auto e : span.edges) matched.insert(e.value());
    for (auto e : track.route) {
        a.route_m += track.graph.length_m(e);
        if (matched.count(e.value())) a.matched_m += track.graph.length_m(e);
    }
    a.track = track.name;
    a.points = pts.size();
    a.spans = result.spans.size();
    a.breaks = result.breaks;
    a.unmatched_points = result.unmatched.size();
    a.outliers = result.outliers;
    a.outside_points = result.outside.size();
    return a;
}

}  // namespace

KubickaReport match_kubicka(const std::vector<std::string>& folders,
                            const matching::MatchOptions& options) {
    KubickaReport r;
    double route_m = 0, matched_m = 0, seconds = 0;
    for (const auto& folder : folders) {
        const auto& a = r.tracks.emplace_back(match_track(folder, options));
        route_m += a.route_m, matched_m += a.matched_m, seconds += a.seconds;
        r.points += a.points;
        std::cerr << a.track << ": " << std::fixed << std::setprecision(4) << a.accuracy() << " of "
                  << std::setprecision(0) << a.route_m << " m matched, " << a.points << " points\n";
    }
    r.overall_accuracy = route_m > 0 ? matched_m / route_m : 1.0;
    r.points_per_second = seconds > 0 ? static_cast<double>(r.points) / seconds : 0.0;
    r.peak_rss_mb = peak_rss_mb();
    return r;
}

json KubickaReport::to_json() const {
    json list = json::array();
    for (const auto& t : tracks)
        list.push_back({{"track", t.track},
                        {"points", t.points},
                        {"accuracy", t.accuracy()},
                        {"spans", t.spans},
                        {"breaks", t.breaks},
                        {"unmatched_points", t.unmatched_points},
                        {"outliers", t.outliers},
                        {"outside_points", t.outside_points},
                        {"seconds", t.seconds}});
    return {{"tracks", list},
            {"peak_rss_mb", peak_rss_mb},
            {"overall_accuracy", overall_accuracy},
            {"points", points},
            {"points_per_second", points_per_second}};
}

}  // namespace routepref::pipeline
