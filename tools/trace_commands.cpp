// routepref traces import: GPS files into the trip log. routepref trips export: matched routes
// beside their raw points as GeoJSON.
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "graph/fingerprint.hpp"
#include "importers/trace_readers.hpp"
#include "store/database.hpp"
#include "tools/commands.hpp"
#include "tools/common.hpp"
#include "tools/pipeline.hpp"

namespace routepref::tools {

using nlohmann::json;

namespace {

bool ends_with(const std::string& s, const std::string& suffix) {
    return s.size() >= suffix.size() &&
           s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// The hash of the file's bytes, hex: the same content imported twice is recognised.
std::string file_hash(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::runtime_error(path + ": cannot open file");
    std::ostringstream bytes;
    bytes << in.rdbuf();
    std::ostringstream out;
    out << std::hex << content_hash(bytes.str());
    return out.str();
}

// The reader for a file: by extension, and for CSV by whether the header has POLYLINE.
std::string detect_format(const std::string& path) {
    if (ends_with(path, ".gpx")) return "gpx";
    if (ends_with(path, ".xml") || ends_with(path, ".xml.gz")) return "fcd";
    if (ends_with(path, ".csv")) {
        std::ifstream in(path);
        std::string header;
        std::getline(in, header);
        return header.find("POLYLINE") != std::string::npos ? "porto" : "csv";
    }
    throw std::runtime_error(path + ": cannot tell the format from the name; give --format");
}

std::vector<importers::Trace> read_traces(const std::string& path, const std::string& format,
                                          const importers::CsvColumns& columns,
                                          std::vector<importers::ParseError>* skipped) {
    if (format == "csv") return importers::read_csv_traces(path, columns, skipped);
    if (format == "gpx") return importers::read_gpx(path, skipped);
    if (format == "porto") return importers::read_porto_csv(path, skipped);
    auto traces = importers::read_fcd(path, skipped);
    for (const auto& t : traces)
        for (const auto& p : t.points)
            if (std::abs(p.lat) > 90 || std::abs(p.lon) > 180)
                throw importers::ParseError(path, t.line,
                                            "vehicle '" + t.id +
                                                "' has x/y network coordinates, not lon/lat; "
                                                "run SUMO with --fcd-output.geo true");
    return traces;
}

}  // namespace

int traces_import(const TracesImportOptions& o) {
    struct FileData {
        store::TraceFileRow file;
        std::vector<store::TraceRow> traces;
        std::size_t points = 0;
    };
    std::vector<FileData> files;
    for (const auto& path : o.files) {
        const std::string format = o.format == "auto" ? detect_format(path) : o.format;
        std::vector<importers::ParseError> skipped;
        const auto traces = read_traces(path, format, o.columns, o.skip_bad ? &skipped : nullptr);
        FileData d;
        d.file = {path, file_hash(path), format, {}};
        for (const auto& e : skipped) d.file.skipped.push_back(e.what());
        for (const auto& t : traces) {
            if (t.points.empty()) continue;
            store::TraceRow row;
            row.name = t.id;
            row.line = t.line;
            for (const auto& p : t.points)
                row.points.push_back({p.t, p.lon, p.lat, p.speed, p.heading});
            d.points += row.points.size();
            d.traces.push_back(std::move(row));
        }
        std::cerr << path << ": " << d.traces.size() << " traces, " << d.points << " points ("
                  << format << ")";
        if (!skipped.empty()) std::cerr << ", " << skipped.size() << " bad rows skipped";
        std::cerr << "\n";
        for (std::size_t i = 0; i < std::min<std::size_t>(skipped.size(), 5); ++i)
            std::cerr << "  skipped " << skipped[i].what() << "\n";
        files.push_back(std::move(d));
    }
    store::Database db(o.db);
    json report = json::array();
    std::size_t imported = 0;
    db.transaction([&] {
        for (const auto& d : files) {
            const bool added = db.add_trace_file(d.file, d.traces);
            if (added) imported += d.traces.size();
            if (!added) std::cerr << d.file.path << ": already imported, nothing added\n";
            report.push_back({{"file", d.file.path},
                              {"format", d.file.reader},
                              {"traces", added ? d.traces.size() : 0},
                              {"points", added ? d.points : 0},
                              {"skipped_rows", d.file.skipped},
                              {"status", added ? "imported" : "already imported"}});
        }
    });
    std::cout << json{{"files", report}, {"imported_traces", imported}}.dump(2) << "\n";
    return 0;
}

int trips_export(const TripsExportOptions& o) {
    const auto g = load_graph(o.net, o.vclass);
    const store::Database db(o.db);
    const auto trips = db.trips(graph::fingerprint(g));
    std::vector<json> features;
    std::size_t n = 0;
    for (const auto& t : trips) {
        if (n++ == o.limit) break;
        std::vector<graph::EdgeIndex> edges;
        for (auto e : edge_indices(g, t.edges)) edges.push_back(graph::EdgeIndex(e));
        json props = {{"kind", "matched"}, {"trip", t.id}, {"source", t.source}};
        if (t.trace_id) {
            props["confidence"] = t.confidence;
            props["entry_times"] = t.times;
            props["exit_times"] = t.exit_times;
            props["first_point"] = t.first_point;
            props["last_point"] = t.last_point;
        }
        features.push_back(route_feature(g, edges, props));
        if (!t.trace_id) continue;
        const auto trace = db.trace(t.trace_id);
        json coords = json::array(), times = json::array();
        for (std::size_t k = t.first_point; trace && k <= t.last_point && k < trace->points.size();
             ++k) {
            coords.push_back({trace->points[k].lon, trace->points[k].lat});
            times.push_back(trace->points[k].t);
        }
        features.push_back({{"type", "Feature"},
                            {"geometry", {{"type", "LineString"}, {"coordinates", coords}}},
                            {"properties",
                             {{"kind", "raw"},
                              {"trip", t.id},
                              {"trace", trace ? trace->name : ""},
                              {"file", trace ? trace->file : ""},
                              {"times", times}}}});
    }
    std::cerr << "exported " << std::min(trips.size(), o.limit) << " of " << trips.size()
              << " trips\n";
    const std::string text = geojson_collection(std::move(features)).dump() + "\n";
    if (o.out.empty()) {
        std::cout << text;
        return 0;
    }
    std::ofstream out(o.out);
    out << text;
    if (!out) throw std::runtime_error(o.out + ": cannot write");
    return 0;
}

}  // namespace routepref::tools
