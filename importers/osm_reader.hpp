#pragma once
// OpenStreetMap reader (.osm, .osm.gz, .osm.bz2, .osm.pbf; libosmium) into graph::RoadGraph.
//
// Ways: highway = motorway, trunk, primary, secondary, tertiary, unclassified, residential,
// living_street, service, road and the *_link roads; dropped when access=no|private (unless
// motor_vehicle/motorcar says yes), motor_vehicle=no, motorcar=no or area=yes. Ways are split
// at junctions: nodes shared with any other highway way (a car road, a private driveway or a
// footway alike), way ends, and traffic signals, as netconvert does; a two-way segment gives
// two edges
// ("WAY#k" along the way, "-WAY#k" against it). oneway=yes|true|1 and -1|reverse are obeyed;
// oneway=reversible|alternating ways are skipped (their direction changes in time);
// junction=roundabout|circular, motorway and motorway_link imply oneway=yes.
//
// Attributes: geodesic length; maxspeed (and maxspeed:forward/backward) in km/h, "mph",
// "knots", "walk" (5 km/h), "none" (the class default) and zone values (see
// parse_maxspeed_kmh); lanes (lanes:forward/backward, else lanes split between directions,
// larger half forward); where tags are missing, the class defaults of SUMO's netconvert
// typemap (osmNetconvert.typ.xml), so that routes compare with SUMO's. traffic_light: the
// edge ends at a highway=traffic_signals node.
//
// Transitions at every junction from each incoming to each outgoing edge; the turn angle
// from the geometry, the class by graph::turn_class_from_angle; U-turns onto the reverse of
// the same segment only at dead ends (unless allow_uturns). Turn restrictions (type=
// restriction with from way, via node, to way; no_* removes the movement, only_* removes
// every other movement from that way) are applied; via-way restrictions are skipped with a
// warning.
#include <optional>
#include <string>
#include <string_view>

#include "graph/road_graph.hpp"
#include "importers/diagnostics.hpp"

namespace routepref::importers {

struct OsmOptions {
    bool allow_uturns = false;  // also at junctions that are not dead ends
};

graph::RoadGraph read_osm(const std::string& path, const OsmOptions& options,
                          Diagnostics& diagnostics);

// "50", "50 km/h", "30 mph", "10 knots", "walk", "PT:urban", "DE:zone30", "RU:living_street"...
// nullopt for "none", "signals", "variable" and anything unreadable.
// Speeds above kFastestKmh, NaN and infinities are not understood (nullopt).
std::optional<double> parse_maxspeed_kmh(std::string_view value);
constexpr double kFastestKmh = 360;
// lanes=N beyond this is not understood (the class default is used, with a warning).
constexpr int kMostLanes = 16;

}  // namespace routepref::importers
