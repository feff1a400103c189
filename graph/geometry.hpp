#pragma once
#include <limits>
#include <optional>
#include <span>
#include <string_view>

#include "graph/road_class.hpp"

namespace routepref::graph {

struct LonLat {
    double lon = 0;
    double lat = 0;
};

// One GPS fix, the one form a position with a time has everywhere: read from a file, stored
// in the trip log, simulated, matched.
struct GpsPoint {
    double lon = 0, lat = 0;
    double t = 0;  // seconds
    // As the source gives them (m/s, degrees clockwise from north); NaN where it has none.
    double speed = std::numeric_limits<double>::quiet_NaN();
    double heading = std::numeric_limits<double>::quiet_NaN();
    LonLat position() const { return {lon, lat}; }
};

// Planar coordinates in metres (SUMO net coordinates, or a local projection).
struct XY {
    double x = 0;
    double y = 0;
};

// "LON,LAT" exactly (two numbers as from_chars reads them, nothing around them); none otherwise.
// Range and finiteness are the caller's to check.
std::optional<LonLat> parse_lonlat(std::string_view text);

// Great-circle distance in metres (haversine, mean Earth radius).
double haversine_m(LonLat a, LonLat b);

// Length of a polyline in metres.
double polyline_length_m(std::span<const XY> shape);

// Signed turn angle in degrees, (-180, 180], from the last segment of `in` to the first
// segment of `out`: positive turns left (counter-clockwise), 0 is straight on.
double turn_angle_deg(std::span<const XY> in, std::span<const XY> out);

// Turn class by angle (documented thresholds): |a| < 30 straight, 30..150 left/right
// (sharp turns up to 150 included), beyond 150 a U-turn.
TurnClass turn_class_from_angle(double angle_deg);

}  // namespace routepref::graph
