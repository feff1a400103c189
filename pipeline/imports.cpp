#include "pipeline/imports.hpp"

#include <algorithm>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>

#include "importers/network.hpp"
#include "importers/trip_file.hpp"
#include "pipeline/trip_log.hpp"

namespace routepref::pipeline {

using nlohmann::json;

json TripImportReport::to_json() const {
    return {{"imported", imported}, {"skipped_files", skipped_files}};
}

TripImportReport import_trip_files(store::Database& db, const Network& net,
                                   const std::vector<std::string>& files) {
    const auto& g = net.graph;
    TripImportReport report;
    std::vector<store::TripRow> rows;
    std::vector<std::string> keys;  // of the files read so far: the same file twice in one call
    auto already = [&](const std::string& key) {
        if (std::find(keys.begin(), keys.end(), key) != keys.end()) return true;
        keys.push_back(key);
        return false;
    };
    for (const auto& file : files) {
        const auto trips = importers::read_trip_file(file, g);
        // Known by content on this network, whatever the path it is given under: the source
        // is file:HASH:PATH, and any source with file:HASH: means these trips are stored.
        std::string all = net.fingerprint + "\n";
        for (const auto& t : trips) all += json(edge_ids(g, t.edges)).dump() + "\n";
        std::ostringstream key;
        key << "file:" << std::hex << content_hash(all) << ":";
        const std::string source = key.str() + file;
        if (db.has_source_prefix(key.str()) || already(key.str())) {
            std::cerr << file << ": already imported, skipped\n";
            ++report.skipped_files;
            continue;
        }
        for (std::size_t i = 0; i < trips.size(); ++i) {
            store::TripRow r;
            r.edges = edge_ids(g, trips[i].edges);
            r.source = source;
            r.split = hash_split(source, i, false);
            rows.push_back(std::move(r));
        }
        std::cerr << file << ": " << trips.size() << " trips\n";
    }
    const auto net_id = db.network(net.path, net.fingerprint, g.num_edges(), g.num_transitions());
    db.add_trips(net_id, rows);
    report.imported = rows.size();
    return report;
}

namespace {

// The hash of the file's bytes, hex, read in chunks: the same content imported twice is
// recognised, and a large file is never held whole.
std::string file_hash(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::runtime_error(path + ": cannot open file");
    std::vector<char> chunk(1 << 20);
    std::uint64_t h = content_hash({});
    while (in.read(chunk.data(), static_cast<std::streamsize>(chunk.size())) || in.gcount() > 0)
        h = content_hash({chunk.data(), static_cast<std::size_t>(in.gcount())}, h);
    std::ostringstream out;
    out << std::hex << h;
    return out.str();
}

// What one file gave, on stderr: counts, then the first rows skipped and warnings.
void print_summary(const std::string& path, const std::string& format, std::size_t traces,
                   std::size_t points, const std::vector<std::string>& skipped,
                   const std::vector<std::string>& warnings) {
    std::cerr << path << ": " << traces << " traces, " << points << " points (" << format << ")";
    if (!skipped.empty()) std::cerr << ", " << skipped.size() << " bad rows skipped";
    std::cerr << "\n";
    for (std::size_t i = 0; i < std::min<std::size_t>(skipped.size(), 5); ++i)
        std::cerr << "  skipped " << skipped[i] << "\n";
    for (std::size_t i = 0; i < std::min<std::size_t>(warnings.size(), 5); ++i)
        std::cerr << "  warning: " << warnings[i] << "\n";
}

struct ReadFile {
    store::TraceFileRow file;
    std::vector<store::TraceRow> traces;
    std::size_t points = 0;
    std::vector<std::string> warnings;
};

ReadFile read_trace_file(const std::string& path, const TraceImportSettings& s) {
    const std::string format = s.format == "auto" ? importers::detect_trace_format(path) : s.format;
    std::vector<importers::ParseError> skipped;
    const auto traces =
        importers::read_traces(path, format, s.columns, s.skip_bad ? &skipped : nullptr);
    ReadFile d;
    d.file = {path, file_hash(path), format, {}};
    for (const auto& e : skipped) d.file.skipped.push_back(e.what());
    // Real files repeat trace ids (the public Porto data does): every trace is kept, a repeat
    // named apart by its line, with a warning naming both lines.
    std::map<std::string, std::size_t> first_line;  // of each name stored
    for (const auto& t : traces) {
        if (t.points.empty()) continue;
        store::TraceRow row;
        row.name = t.id;
        if (const auto [at, fresh] = first_line.emplace(t.id, t.line); !fresh) {
            row.name = t.id + "#line" + std::to_string(t.line);
            while (first_line.count(row.name)) row.name += "'";  // that name taken as well
            d.warnings.push_back(path + ":" + std::to_string(t.line) + ": trace id '" + t.id +
                                 "' repeats the one at line " + std::to_string(at->second) +
                                 "; stored as '" + row.name + "'");
            first_line.emplace(row.name, t.line);
        }
        row.line = t.line;
        row.points = t.points;
        d.points += row.points.size();
        d.traces.push_back(std::move(row));
    }
    print_summary(path, format, d.traces.size(), d.points, d.file.skipped, d.warnings);
    return d;
}

}  // namespace

json TraceImportReport::to_json() const {
    json list = json::array();
    for (const auto& f : files)
        list.push_back({{"file", f.file},
                        {"format", f.format},
                        {"traces", f.traces},
                        {"points", f.points},
                        {"skipped_rows", f.skipped_rows},
                        {"warnings", f.warnings},
                        {"status", f.imported ? "imported" : "already imported"}});
    return {{"files", list}, {"imported_traces", imported_traces}};
}

namespace {

// A GPS CSV imported as it is read, inside the caller's transaction: its memory does not grow
// with the file (the fixes go straight to the store, which sorts the traces that came out of
// time order). The same checks and outcomes as reading it whole.
TraceFileReport stream_csv_file(store::Database& db, const std::string& path,
                                const TraceImportSettings& s) {
    TraceFileReport f{path, "csv", 0, 0, {}, {}, false};
    const std::string hash = file_hash(path);
    if (db.has_trace_file(hash)) {
        std::cerr << path << ": already imported, nothing added\n";
        return f;
    }
    store::TraceFileWriter writer(db, {path, hash, "csv", {}});
    std::vector<importers::ParseError> skipped;
    std::size_t fixes = 0;
    importers::read_csv_fixes(
        path, s.columns, s.skip_bad ? &skipped : nullptr,
        [&](const std::string& id, const graph::GpsPoint& p, std::size_t line) {
            if (const auto earlier = writer.add(id, line, p)) {
                importers::ParseError e(path, line,
                                        "trace '" + id + "' repeats the time " +
                                            std::to_string(p.t) + " of line " +
                                            std::to_string(earlier));
                if (!s.skip_bad) throw e;
                skipped.push_back(e);
            }
            if (++fixes % 1000000 == 0)
                std::cerr << path << ": " << fixes / 1000000 << "M fixes read\n";
        });
    for (const auto& r : writer.sort_traces(s.skip_bad)) {
        importers::ParseError e(path, r.first_line,
                                "trace '" + r.trace + "' repeats the time " + std::to_string(r.t) +
                                    " (its rows are out of time order)");
        if (!s.skip_bad) throw e;
        skipped.push_back(e);
    }
    for (const auto& e : skipped) f.skipped_rows.push_back(e.what());
    writer.set_skipped(f.skipped_rows);
    // An interleaved file resumes every trace: the first warnings, then how many there were.
    const auto& resumed = writer.resumed();
    for (std::size_t i = 0; i < std::min(resumed.size(), importers::Diagnostics::kKept); ++i)
        f.warnings.push_back(path + ":" + std::to_string(resumed[i].second) + ": rows of trace '" +
                             resumed[i].first +
                             "' resume after other traces' rows; read as one trace");
    if (resumed.size() > importers::Diagnostics::kKept)
        f.warnings.push_back(path + ": " + std::to_string(resumed.size()) +
                             " traces in all resume after other traces' rows");
    f.traces = writer.traces(), f.points = writer.points(), f.imported = true;
    print_summary(path, "csv", f.traces, f.points, f.skipped_rows, f.warnings);
    return f;
}

}  // namespace

TraceImportReport import_trace_files(store::Database& db, const std::vector<std::string>& paths,
                                     const TraceImportSettings& settings) {
    // XML files are read whole first (they are documents); a CSV streams inside the
    // transaction. Either way one bad file imports nothing.
    std::vector<std::string> formats;
    std::vector<std::optional<ReadFile>> files;
    for (const auto& path : paths) {
        formats.push_back(settings.format == "auto" ? importers::detect_trace_format(path)
                                                    : settings.format);
        TraceImportSettings one = settings;
        one.format = formats.back();
        files.push_back(formats.back() == "csv" ? std::nullopt
                                                : std::optional(read_trace_file(path, one)));
    }
    TraceImportReport report;
    db.transaction([&] {
        for (std::size_t i = 0; i < paths.size(); ++i) {
            if (!files[i]) {
                report.files.push_back(stream_csv_file(db, paths[i], settings));
                report.imported_traces += report.files.back().traces;
                continue;
            }
            const auto& d = *files[i];
            TraceFileReport f{d.file.path, d.file.reader, 0, 0, d.file.skipped, d.warnings, false};
            f.imported = db.add_trace_file(d.file, d.traces);
            if (f.imported) {
                f.traces = d.traces.size(), f.points = d.points;
                report.imported_traces += d.traces.size();
            } else {
                std::cerr << d.file.path << ": already imported, nothing added\n";
            }
            report.files.push_back(std::move(f));
        }
    });
    return report;
}

}  // namespace routepref::pipeline
