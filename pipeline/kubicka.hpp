#pragma once
// The matcher scored on the Kubicka et al. benchmark: each track matched against its own map,
// accuracy = share of the ground-truth route's length on matched edges.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "matching/map_matcher.hpp"

namespace routepref::pipeline {

struct TrackAccuracy {
    std::string track;
    std::size_t points = 0, spans = 0, breaks = 0, unmatched_points = 0, outliers = 0;
    std::size_t outside_points = 0;  // beyond the map's area
    double route_m = 0, matched_m = 0;  // ground-truth route length, and on matched edges
    double seconds = 0;                 // matching alone
    double accuracy() const { return route_m > 0 ? matched_m / route_m : 1.0; }
};
struct KubickaReport {
    std::vector<TrackAccuracy> tracks;
    double overall_accuracy = 1;  // over all tracks' length
    std::size_t points = 0;
    double points_per_second = 0, peak_rss_mb = 0;
    nlohmann::json to_json() const;
};
// Reads and matches each benchmark folder (NNN/NNN.nodes, .arcs, .track, .route); progress
// per track on stderr.
KubickaReport match_kubicka(const std::vector<std::string>& folders,
                            const matching::MatchOptions& options);

}  // namespace routepref::pipeline
