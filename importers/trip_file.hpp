#pragma once
// Readers for trips given as edge sequences: text files (one trip per line, edge ids
// separated by spaces or commas, '#' comments where a word starts: "e#4" is an edge id) and SUMO
// route files (<route edges="..."> inside <vehicle>, plain or gzipped). Every trip is checked
// against the graph: unknown edges, moves that are not transitions and trips that pass their
// destination before the end fail with file and line.
#include <string>
#include <vector>

#include "graph/road_graph.hpp"
#include "importers/diagnostics.hpp"

namespace routepref::importers {

struct EdgeSequence {
    std::vector<graph::EdgeIndex> edges;
    std::size_t line = 0;
};

std::vector<EdgeSequence> read_trip_file(const std::string& path, const graph::RoadGraph& graph);

}  // namespace routepref::importers
