#pragma once
#include <string>

#include "graph/road_graph.hpp"

namespace routepref::graph {

// A content fingerprint of everything a model depends on: edge ids, junctions, lengths,
// speeds, lanes, classes, lights and transitions with their turn classes (FNV-1a 64, hex).
// Two imports of the same network agree; any change to the graph changes it.
std::string fingerprint(const RoadGraph& graph);

}  // namespace routepref::graph
