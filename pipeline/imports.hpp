#pragma once
// Imports into the trip log, each one transaction: trip files (edge-id lines or SUMO routes)
// and GPS trace files. Every file is read and checked before anything is written, so one bad
// file imports nothing; a file whose content is stored already is skipped.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "importers/trace_readers.hpp"
#include "pipeline/network.hpp"
#include "store/database.hpp"

namespace routepref::pipeline {

struct TripImportReport {
    std::size_t imported = 0, skipped_files = 0;
    nlohmann::json to_json() const;
};
TripImportReport import_trip_files(store::Database& db, const Network& net,
                                   const std::vector<std::string>& files);

struct TraceImportSettings {
    std::string format = "auto";  // auto (importers::detect_trace_format) | csv | gpx | fcd | porto
    importers::CsvColumns columns;
    bool skip_bad = false;  // leave out malformed rows (reported) instead of refusing the file
};
struct TraceFileReport {
    std::string file, format;
    std::size_t traces = 0, points = 0;  // 0 when already imported
    std::vector<std::string> skipped_rows;
    std::vector<std::string> warnings;  // "FILE:LINE: what", e.g. a repeated trace id renamed
    bool imported = false;
};
struct TraceImportReport {
    std::vector<TraceFileReport> files;
    std::size_t imported_traces = 0;
    nlohmann::json to_json() const;
};
TraceImportReport import_trace_files(store::Database& db, const std::vector<std::string>& paths,
                                     const TraceImportSettings& settings);

}  // namespace routepref::pipeline
