#pragma once
// GPS trace readers. Every reader returns traces (id, points in time order, the line the
// trace starts on) and throws ParseError naming the file, the line and what is wrong.
// Coordinates are parsed with std::from_chars into double (no precision lost).
//
//  - CSV with a header: trace id, time (ISO 8601 such as 2013-07-01T00:00:58Z, with an
//    optional fraction and Z or +hh:mm offset, or Unix seconds), lat, lon; other columns are
//    ignored except optional speed and heading; CsvColumns maps other column names. Rows are
//    grouped by id, then sorted by time.
//  - GPX 1.1: each trk is one trace, trkseg/trkpt with lat/lon attributes and <time> (ISO
//    8601, or plain seconds as SUMO's traceExporter writes).
//  - SUMO FCD (--fcd-output, plain or gzipped): one trace per vehicle, x/y as written (lon/lat
//    when the run used --fcd-output.geo), with its speed and angle.
//  - The Porto taxi CSV (ECML/PKDD 2015): one trip per row, POLYLINE a JSON list of [lon, lat]
//    every 15 s from TIMESTAMP (Unix seconds).
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "graph/geometry.hpp"  // GpsPoint
#include "importers/diagnostics.hpp"

namespace routepref::importers {

struct Trace {
    std::string id;
    std::vector<graph::GpsPoint> points;
    std::size_t line = 0;
    // CSV: the first line where the trace's rows resume after another trace's (0 if they are
    // contiguous): the rows are still read as one trace, sorted by time.
    std::size_t resumed_line = 0;
};

struct CsvColumns {
    std::string id = "id", time = "time", lat = "lat", lon = "lon";
    std::string speed = "speed", heading = "heading";  // optional: read when in the header
};

// Every fix is checked: finite numbers, latitudes within ±90 and longitudes within ±180
// (CSV, GPX, Porto), times within ±1e10 s that increase along a trace (a CSV trace's rows are
// sorted first, so only a repeated time is wrong there), speeds of 0 to 1000 m/s; trace ids
// are at most 256 bytes of valid UTF-8. A file's values are shown in messages cut to 60
// bytes, with bytes that are not printable ASCII escaped.
// With `skipped`, a malformed row (CSV), point (GPX) or vehicle sample (FCD) is recorded
// there and left out instead of failing the read; a file that cannot be read at all (no
// header column, malformed XML) still fails.
std::vector<Trace> read_csv_traces(const std::string& path, const CsvColumns& columns = {},
                                   std::vector<ParseError>* skipped = nullptr);
// The same file row by row, in file order, each fix checked as above but not grouped, sorted
// or checked for repeated times: for imports whose memory must not grow with the file. The
// sink gets the trace id, the fix and its line.
using CsvFixSink =
    std::function<void(const std::string& id, const graph::GpsPoint& fix, std::size_t line)>;
void read_csv_fixes(const std::string& path, const CsvColumns& columns,
                    std::vector<ParseError>* skipped, const CsvFixSink& on_fix);
std::vector<Trace> read_gpx(const std::string& path, std::vector<ParseError>* skipped = nullptr);
std::vector<Trace> read_fcd(const std::string& path, std::vector<ParseError>* skipped = nullptr);
std::vector<Trace> read_porto_csv(const std::string& path,
                                  std::vector<ParseError>* skipped = nullptr);

// "2013-07-01T00:00:58Z", "2013-07-01 00:00:58.5+01:00" or "1372636858" -> Unix seconds.
// Returns false on anything else.
bool parse_time(std::string_view text, double& seconds);

}  // namespace routepref::importers
