#pragma once
// SUMO floating car data (--fcd-output, plain or gzipped): one trace per vehicle, in time
// order, with x/y as written: lon/lat when the run used --fcd-output.geo, net metres
// otherwise (the file itself does not say which).
#include <map>
#include <string>
#include <vector>

#include "importers/diagnostics.hpp"
#include "importers/kubicka.hpp"  // GpsPoint

namespace routepref::importers {

struct FcdTraces {
    std::map<std::string, std::vector<GpsPoint>> by_vehicle;  // GpsPoint lon = x, lat = y
};

// Throws ParseError (file, line) on malformed XML or a non-numeric time or position.
FcdTraces read_fcd(const std::string& path);

}  // namespace routepref::importers
