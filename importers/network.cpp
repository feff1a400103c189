#include "importers/network.hpp"

#include "importers/osm_reader.hpp"

namespace routepref::importers {

graph::RoadGraph load_network(const std::string& path, const NetworkOptions& options,
                              Diagnostics& diagnostics) {
    if (path.ends_with(".net.xml") || path.ends_with(".net.xml.gz"))
        return read_sumo_net(path, SumoNetOptions{options.vclass}, diagnostics);
    for (const char* ext : {".osm", ".osm.gz", ".osm.bz2", ".osm.pbf", ".pbf", ".osm.xml"})
        if (path.ends_with(ext)) {
            if (options.vclass != "passenger")
                throw ParseError(path, 0, "OSM networks are read for cars only (vClass passenger)");
            return read_osm(path, {}, diagnostics);
        }
    throw ParseError(path, 0,
                     "unknown network format (expected .net.xml[.gz] or .osm[.gz|.bz2|.pbf])");
}

}  // namespace routepref::importers
