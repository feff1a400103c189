#pragma once
// Cuts a GPS trace into trips: at a gap in time longer than max_gap_s, and at a stop, where
// the vehicle stays within stop_radius_m of one point for longer than max_stop_s (the trip
// ends where the stop begins and the next starts where it ends). Pieces of fewer than two
// points are dropped.
#include <cstddef>
#include <vector>

#include "importers/trace_readers.hpp"

namespace routepref::importers {

struct SplitOptions {
    double max_gap_s = 120;
    double max_stop_s = 180;
    double stop_radius_m = 30;
};

struct PointRange {
    std::size_t first = 0, last = 0;  // inclusive point indices
};

std::vector<PointRange> split_trips(const std::vector<graph::GpsPoint>& points,
                                    const SplitOptions& options = {});

}  // namespace routepref::importers
