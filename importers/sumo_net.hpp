#pragma once
// SUMO network reader (.net.xml, .net.xml.gz) into graph::RoadGraph.
//
// Kept: normal edges (no `function`, or function="normal") with at least one lane the vehicle
// class may use. One transition per edge pair that has a <connection> whose from- and
// to-lane both allow the class. Turn class from the connection's `dir`: s straight, l and L
// (partially left) left, r and R (partially right) right, t U-turn; `invalid` is read as
// straight with a warning. Net coordinates become lon/lat through <location> (PROJ); a
// network with projParameter="!" is not geo-referenced.
//
// Per edge: length of the first usable lane (m), the fastest usable lane's speed (m/s), the
// number of usable lanes, road class from `type` (graph/road_class.hpp), `priority`,
// traffic light = the edge ends at a junction of type traffic_light*. Defaults for missing
// optional attributes, each counted as a warning naming the edge: speed 13.89 m/s, length
// from the lane shape, type -> class other, priority 0, lane shape -> straight line between
// the junctions.
#include <string>

#include "graph/road_graph.hpp"
#include "importers/diagnostics.hpp"

namespace routepref::importers {

struct SumoNetOptions {
    std::string vclass = "passenger";
};

// Throws ParseError (file, line, what) on malformed input.
graph::RoadGraph read_sumo_net(const std::string& path, const SumoNetOptions& options,
                               Diagnostics& diagnostics);

// The fastest lane speed a network may give (m/s, 360 km/h); faster is refused as no road's.
constexpr double kFastest = 100;
// The largest edge priority, either sign (SUMO's are small whole numbers: -1 to about 15).
constexpr double kHighestPriority = 1e6;

// Reads a whole file, gunzipping it if it is gzip-compressed. Throws ParseError, also when a
// gzipped file inflates past inflate_limit(its size): kInflateRatio times its size, at least
// kInflateFloor bytes. Real XML inflates 5 to 20 times; a bomb (zeros) 1000 times.
constexpr std::size_t kInflateRatio = 200, kInflateFloor = std::size_t{256} << 20;
std::size_t inflate_limit(std::size_t compressed_bytes);
std::string read_maybe_gzipped(const std::string& path);

}  // namespace routepref::importers
