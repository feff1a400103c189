// Map matching of the real Porto taxi trips (../shared/data/porto) on the OSM graph of Porto:
// share of trips matched end to end (one span, every point matched), points per second, peak
// memory, and a GeoJSON of a few trips (matched route and raw points side by side).
// Usage: porto_match OSM.pbf TRIPS.csv OUT.geojson [sigma beta radius candidates] -> JSON
#include <sys/resource.h>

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
    const auto trips = importers::read_porto_csv(argv[2]);
    std::size_t points = 0, whole = 0, with_points = 0, breaks = 0, unmatched = 0, outliers = 0;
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
        breaks += r.breaks, unmatched += r.unmatched.size() - r.outliers, outliers += r.outliers;
        whole += r.spans.size() == 1 &&
                 r.unmatched.size() == r.outliers;  // outliers dropped, rest one span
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
    std::cout << nlohmann::json{{"trips", with_points},
                                {"matched_end_to_end", static_cast<double>(whole) / with_points},
                                {"breaks", breaks},
                                {"unmatched_points", unmatched},
                                {"outliers", outliers},
                                {"points", points},
                                {"points_per_second", points / seconds},
                                {"peak_rss_mb", ru.ru_maxrss / 1024.0}}
                     .dump()
              << "\n";
}
