#pragma once
// The one entry point for "a network file": picks the reader by file name.
#include <string>

#include "graph/road_graph.hpp"
#include "importers/diagnostics.hpp"
#include "importers/sumo_net.hpp"

namespace routepref::importers {

struct NetworkOptions {
    std::string vclass = "passenger";
};

// .net.xml[.gz] -> SUMO reader; .osm, .osm.gz, .osm.bz2, .osm.pbf -> OSM reader.
// Throws ParseError for unknown formats.
graph::RoadGraph load_network(const std::string& path, const NetworkOptions& options,
                              Diagnostics& diagnostics);

}  // namespace routepref::importers
