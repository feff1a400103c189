#pragma once
// The Porto taxi CSV (ECML/PKDD 2015): one trip per row; POLYLINE is a JSON list of [lon, lat]
// sampled every 15 s from TIMESTAMP (Unix seconds). Columns are found by header name.
#include <string>
#include <vector>

#include "importers/diagnostics.hpp"
#include "importers/kubicka.hpp"  // GpsPoint

namespace routepref::importers {

struct PortoTrip {
    std::string id;
    std::vector<GpsPoint> points;
    std::size_t line = 0;
};

// Throws ParseError with file, line and the offending row.
std::vector<PortoTrip> read_porto_csv(const std::string& path);

}  // namespace routepref::importers
