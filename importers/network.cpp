#include "importers/network.hpp"

#include <cmath>
#include <fstream>

#include "importers/graph_file.hpp"
#include "importers/osm_reader.hpp"

namespace routepref::importers {

graph::RoadGraph load_network(const std::string& path, const NetworkOptions& options,
                              Diagnostics& diagnostics) {
    if (path.ends_with(".net.xml") || path.ends_with(".net.xml.gz"))
        return read_sumo_net(path, SumoNetOptions{options.vclass}, diagnostics);
    if (path.ends_with(".rpgraph")) return read_graph_file(path, options.vclass);
    for (const char* ext : {".osm", ".osm.gz", ".osm.bz2", ".osm.pbf", ".pbf", ".osm.xml"})
        if (path.ends_with(ext)) {
            if (options.vclass != "passenger")
                throw ParseError(path, 0, "OSM networks are read for cars only (vClass passenger)");
            return read_osm(path, {}, diagnostics);
        }
    throw ParseError(
        path, 0,
        "unknown network format (expected .net.xml[.gz], .osm[.gz|.bz2|.pbf] or .rpgraph)");
}

std::string detect_trace_format(const std::string& path) {
    if (path.ends_with(".gpx")) return "gpx";
    if (path.ends_with(".xml") || path.ends_with(".xml.gz")) return "fcd";
    if (path.ends_with(".csv")) {
        std::ifstream in(path);
        std::string header;
        std::getline(in, header);
        return header.find("POLYLINE") != std::string::npos ? "porto" : "csv";
    }
    throw ParseError(path, 0, "cannot tell the format from the name; give --format");
}

std::vector<Trace> read_traces(const std::string& path, const std::string& format,
                               const CsvColumns& columns, std::vector<ParseError>* skipped) {
    if (format == "csv") return read_csv_traces(path, columns, skipped);
    if (format == "gpx") return read_gpx(path, skipped);
    if (format == "porto") return read_porto_csv(path, skipped);
    if (format != "fcd") throw ParseError(path, 0, "unknown trace format '" + format + "'");
    auto traces = read_fcd(path, skipped);
    for (const auto& t : traces)
        for (const auto& p : t.points)
            if (std::abs(p.lat) > 90 || std::abs(p.lon) > 180)
                throw ParseError(path, t.line,
                                 "vehicle '" + t.id +
                                     "' has x/y network coordinates, not lon/lat; "
                                     "run SUMO with --fcd-output.geo true");
    return traces;
}

}  // namespace routepref::importers
