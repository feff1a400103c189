#pragma once
// The entry points for "a network file" and "a GPS trace file": each picks the reader by the
// file's name (and for CSV traces by their header).
#include <string>
#include <vector>

#include "graph/road_graph.hpp"
#include "importers/diagnostics.hpp"
#include "importers/sumo_net.hpp"
#include "importers/trace_readers.hpp"

namespace routepref::importers {

struct NetworkOptions {
    std::string vclass = "passenger";
};

// .net.xml[.gz] -> SUMO reader; .osm, .osm.gz, .osm.bz2, .osm.pbf -> OSM reader; .rpgraph ->
// a graph one of them made, saved (importers/graph_file.hpp).
// Throws ParseError for unknown formats.
graph::RoadGraph load_network(const std::string& path, const NetworkOptions& options,
                              Diagnostics& diagnostics);

// The trace reader for a file: .gpx -> gpx, .xml[.gz] -> fcd, .csv -> porto when the header
// has POLYLINE (the Porto taxi format), else csv. Throws ParseError when the name says nothing.
std::string detect_trace_format(const std::string& path);

// Reads a GPS trace file with the named reader (csv | gpx | fcd | porto). FCD must be in
// lon/lat (SUMO's --fcd-output.geo); network x/y coordinates are refused.
std::vector<Trace> read_traces(const std::string& path, const std::string& format,
                               const CsvColumns& columns, std::vector<ParseError>* skipped);

}  // namespace routepref::importers
