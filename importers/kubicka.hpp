#pragma once
// Reader for the Kubicka et al. (2015) map-matching benchmark folders: NNN.nodes ("lon lat"
// per line, node i = line i), NNN.arcs ("from to", 0-based node numbers; arc j = line j is
// one directed edge "j"), NNN.track ("lon lat t_seconds"), NNN.route (ground-truth arc
// numbers in driving order). Arcs become edges with their geodesic length and a default speed
// of 13.89 m/s; every arc-to-arc movement at a node is a transition (U-turns included).
#include <string>
#include <vector>

#include "graph/road_graph.hpp"
#include "importers/diagnostics.hpp"

namespace routepref::importers {

struct KubickaTrack {
    std::string name;
    graph::RoadGraph graph;
    std::vector<graph::GpsPoint> points;
    std::vector<graph::EdgeIndex> route;  // ground truth
};

// Throws ParseError naming the file and line.
KubickaTrack read_kubicka(const std::string& folder);

}  // namespace routepref::importers
