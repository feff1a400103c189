// Map matching of the real Porto taxi trips (../shared/data/porto, one fix every 15 s) on the
// OSM graph of Porto. The measures of the real-GPS issue:
//  - fixes: beyond the network's area (outside), inside, and inside within radius_m of a road;
//    of the last, the share matched (on a span, not skipped and not an outlier);
//  - trips that stay inside the area: the share matched end to end (one span from the first
//    matched fix to the last, no break; single fixes near no road may be skipped inside it);
//  - points per second on one core, peak memory, and a GeoJSON of a few trips (matched route
//    and raw points side by side).
// Usage: porto_match OSM.pbf TRIPS.csv OUT.geojson [sigma beta radius candidates] -> JSON
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "importers/network.hpp"
#include "importers/trace_readers.hpp"
#include "matching/map_matcher.hpp"

using namespace routepref;

int main(int argc, char** argv) {
    if (argc < 4) {
        std::cerr << "usage: porto_match OSM.pbf TRIPS.csv OUT.geojson\n";
        return 2;
    }
    importers::Diagnostics diag;
    const auto g = importers::load_network(argv[1], {}, diag);
    matching::MatchOptions mo;  // optional: sigma beta radius candidates
    if (argc > 4) mo.sigma_m = std::atof(argv[4]);
    if (argc > 5) mo.beta_m = std::atof(argv[5]);
    if (argc > 6) mo.radius_m = std::atof(argv[6]);
    if (argc > 7) mo.max_candidates = std::atoi(argv[7]);
    const matching::MapMatcher matcher(g, mo);
    const auto& index = matcher.index();
    const auto trips = importers::read_porto_csv(argv[2]);
    std::size_t points = 0, outside = 0, near_road = 0, near_road_matched = 0;
    std::size_t with_points = 0, inside_trips = 0, end_to_end = 0, breaks = 0, outliers = 0;
    std::size_t skipped = 0;  // inside, no road within the radius
    double seconds = 0;
    nlohmann::json features = nlohmann::json::array();
    for (const auto& trip : trips) {
        if (trip.points.size() < 2) continue;
        ++with_points;
        const auto& pts = trip.points;
        const auto t0 = std::chrono::steady_clock::now();
        const auto r = matcher.match(pts);
        seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        points += pts.size();
        outside += r.outside.size();
        breaks += r.breaks, outliers += r.outliers;
        skipped += r.unmatched.size() - r.outliers;
        // the oracle for "near a road" is the candidate index's own geometry, not the HMM
        for (std::size_t i = 0; i < pts.size(); ++i) {
            const auto xy = index.to_local(pts[i].position());
            if (!index.inside_area(xy) || index.near(xy, mo.radius_m, 1).empty()) continue;
            ++near_road;
            const bool on_span = std::any_of(r.spans.begin(), r.spans.end(), [&](const auto& s) {
                return s.first_point <= i && i <= s.last_point;
            });
            near_road_matched +=
                on_span && !std::binary_search(r.unmatched.begin(), r.unmatched.end(), i);
        }
        if (r.outside.empty()) {
            ++inside_trips;
            end_to_end += r.spans.size() == 1;
        }
        if (features.size() < 20 && with_points % 50 == 1) {
            nlohmann::json raw = nlohmann::json::array(), route = nlohmann::json::array();
            for (const auto& p : pts) raw.push_back({p.lon, p.lat});
            for (const auto& span : r.spans) {  // one line per matched span
                nlohmann::json line = nlohmann::json::array();
                for (auto e : span.edges)
                    for (auto p : g.shape_lonlat(e)) line.push_back({p.lon, p.lat});
                route.push_back(line);
            }
            const nlohmann::json props = {
                {"trip", trip.id}, {"spans", r.spans.size()}, {"unmatched", r.unmatched.size()}};
            features.push_back({{"type", "Feature"},
                                {"properties", props},
                                {"geometry", {{"type", "MultiPoint"}, {"coordinates", raw}}}});
            features.push_back(
                {{"type", "Feature"},
                 {"properties", props},
                 {"geometry", {{"type", "MultiLineString"}, {"coordinates", route}}}});
        }
    }
    std::ofstream(argv[3])
        << nlohmann::json{{"type", "FeatureCollection"}, {"features", features}}.dump() << "\n";
    rusage ru{};
    getrusage(RUSAGE_SELF, &ru);
    auto share = [](std::size_t a, std::size_t b) { return b ? static_cast<double>(a) / b : 0.0; };
    std::cout << nlohmann::json{{"trips", with_points},
                                {"inside_trips", inside_trips},
                                {"inside_trips_end_to_end", share(end_to_end, inside_trips)},
                                {"points", points},
                                {"outside_points", outside},
                                {"near_road_points", near_road},
                                {"near_road_matched", share(near_road_matched, near_road)},
                                {"skipped_points", skipped},
                                {"outliers", outliers},
                                {"breaks", breaks},
                                {"points_per_second", points / seconds},
                                {"peak_rss_mb", ru.ru_maxrss / 1024.0}}
                     .dump()
              << "\n";
}
