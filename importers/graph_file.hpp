#pragma once
// routepref's own network file (.rpgraph): a road graph as an importer made it, saved, so that
// it can be read again without parsing its SUMO or OSM source. On the 274 x 274 netgenerate
// grid (309 MB of SUMO XML, 299,208 edges) the SUMO reader takes about 4 s, this one a fraction
// of that, and every MPI process reads the network whole (docs/scaling.md).
//
// Little-endian, fixed-width fields; strings as a u32 byte count and the bytes:
//   "RPGRAPH\n", u32 version (1), string vclass, u8 geo-referenced, u64 edges, u64 transitions,
//   per edge: string id, name, from junction, to junction; f64 length (m), speed (m/s);
//             i32 lanes, priority; u8 road class, traffic light; u32 shape points;
//             the points' f64 x, y (m); where geo-referenced, their f64 lon, lat,
//   per transition (sorted by source, then target): u32 source, target; u8 turn; f64 angle,
//   u32 CRC-32 (zlib's) of every byte before it.
// Read back through graph::RoadGraphBuilder with the saved turn angles: the same graph, field
// for field, and so the same graph::fingerprint (trips and models stay keyed to it).
#include <string>

#include "graph/road_graph.hpp"

namespace routepref::importers {

// Writes `graph`, read for vehicle class `vclass`, to `path` (a temporary file renamed over
// it: never half-written). Throws std::runtime_error where it cannot.
void write_graph_file(const graph::RoadGraph& graph, const std::string& vclass,
                      const std::string& path);

// Reads a file write_graph_file wrote. Throws ParseError (file, byte offset, what) for a file
// that is not one, is truncated or damaged (its CRC-32 differs), or was saved for a vehicle
// class other than `vclass`.
graph::RoadGraph read_graph_file(const std::string& path, const std::string& vclass);

}  // namespace routepref::importers
