#pragma once
// The SQLite store that is the default everywhere: networks (path, content fingerprint),
// trips (edge id sequences, optional times, source, split), the GPS trip log (trace files
// with provenance, traces, points, matches of traces onto networks; matched trips are trips
// that point back to their trace) and models (features, weights, l2, metrics, network
// fingerprint and vehicle class). The schema is versioned with PRAGMA user_version and
// migrated in code; every write runs in one transaction, so a failed or interrupted write
// leaves the database as it was. The store knows trips and models, not algorithms.
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "graph/geometry.hpp"  // GpsPoint

struct sqlite3;

namespace routepref::store {

class StoreError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};
// Another connection held the lock for longer than the busy timeout; nothing was changed.
class BusyError : public StoreError {
  public:
    using StoreError::StoreError;
};

struct TripRow {
    std::int64_t id = 0;
    std::vector<std::string> edges;  // edge ids, origin first
    std::vector<double> times;       // entry time per edge (s), or empty
    std::string source;              // where the trip came from (file, "sample:...", "trace:...")
    std::string split = "train";     // train | validation | test
    // Trips matched from a stored trace: the trace, its points the trip covers, the time
    // each edge was left and the matcher's confidence. Zero / empty for other trips.
    std::int64_t trace_id = 0;
    std::size_t first_point = 0, last_point = 0;
    std::vector<double> exit_times;
    double confidence = 0;
};

// Raw GPS data as imported: one file (its provenance), its traces and their points (speed
// and heading NaN where the file had none: NULL).
struct TraceRow {
    std::int64_t id = 0;
    std::string name;  // the trace's id in its file
    std::size_t line = 0;
    std::vector<graph::GpsPoint> points;
    std::string file;                      // path of the file it came from
    std::vector<std::string> truth_edges;  // the route actually driven, when known (simulation)
};
struct TraceFileRow {
    std::string path;
    std::string content_hash;          // a file whose content is stored is not imported again
    std::string reader;                // csv | gpx | fcd | porto | simulation
    std::vector<std::string> skipped;  // "FILE:LINE: what" of rows left out by --skip-bad
};

// One matching of one trace onto one network: the matcher's parameters, the trips it gave
// and the point ranges it could not match.
struct MatchRow {
    std::int64_t trace_id = 0;
    std::string matcher_json = "{}";
    std::vector<std::pair<std::size_t, std::size_t>> unmatched;  // inclusive point ranges
    std::size_t breaks = 0, outliers = 0;
    std::vector<TripRow> trips;
};

struct ModelRow {
    std::string name;
    std::string network_fingerprint;
    std::string network_path;
    std::string vclass = "passenger";  // the vehicle class whose edges the network was loaded with
    std::vector<std::string> features;
    std::vector<double> weights;  // stored as raw IEEE doubles: bit-for-bit round trip
    double l2 = 0;
    std::string metrics_json = "{}";
    std::string learner = "maxent";      // baselines::learner_names(); weights per feature
    std::string parameters_json = "{}";  // a learner's own parameters (JSON), beside them
    std::string created;                 // set by the database (UTC)
};

// Trips are split by a hash of their key: 80 % train, 10 % validation, 10 % test.
std::string split_for(const std::string& key);

class Database {
  public:
    static constexpr int kSchemaVersion = 5;

    // Opens (creating if needed) and migrates to kSchemaVersion. Refuses a newer schema.
    explicit Database(const std::string& path);
    ~Database();
    Database(const Database&) = delete;
    Database& operator=(const Database&) = delete;

    // Runs f inside BEGIN IMMEDIATE ... COMMIT; rolls back and rethrows on any exception.
    // Nested calls join the outermost transaction.
    void transaction(const std::function<void()>& f);

    // The id of the network with this fingerprint, inserting it if new.
    std::int64_t network(const std::string& path, const std::string& fingerprint, std::size_t edges,
                         std::size_t transitions);
    // Adds trips of a network in one transaction; returns how many were added.
    std::size_t add_trips(std::int64_t network_id, const std::vector<TripRow>& trips);
    // Moves each trip (by id) to its split, in one transaction; an unknown trip or split name
    // changes nothing.
    void set_splits(const std::vector<std::pair<std::int64_t, std::string>>& splits);
    // Trips of the network with this fingerprint, in insertion order; split "" means all;
    // only those with ids in [first_id, end_id) (a share of them: trip_shares).
    std::vector<TripRow> trips(
        const std::string& fingerprint, const std::string& split = "",
        std::int64_t first_id = std::numeric_limits<std::int64_t>::min(),
        std::int64_t end_id = std::numeric_limits<std::int64_t>::max()) const;
    // The trips(fingerprint, split) cut into `parts` shares in order, of sizes that differ by
    // at most one: share i is the ids in [bounds[i], bounds[i + 1]), parts + 1 bounds. The
    // last is past the last trip stored now, so that a trip added later falls in no share.
    std::vector<std::int64_t> trip_shares(const std::string& fingerprint, const std::string& split,
                                          std::size_t parts) const;
    // Whether any trip with this source is stored (imports are idempotent by source).
    bool has_source(const std::string& source) const;
    // The profile (JSON) a sampled draw with this source came from, when it was recorded.
    std::optional<std::string> sample_profile(const std::string& source) const;
    void record_sample(const std::string& source, const std::string& profile_json);
    // Whether any trip's source starts with `prefix` (non-empty).
    bool has_source_prefix(const std::string& prefix) const;

    // Adds a trace file and its traces in the current or a new transaction. Returns false and
    // adds nothing when a file with the same content hash is already stored.
    bool add_trace_file(const TraceFileRow& file, const std::vector<TraceRow>& traces);
    bool has_trace_file(const std::string& content_hash) const;
    // Stored traces in insertion order; with a network id, only those not yet matched on it.
    // Without points, only the traces' own columns are read (no point rows).
    std::vector<TraceRow> traces(std::int64_t unmatched_on_network = 0,
                                 bool with_points = true) const;
    std::optional<TraceRow> trace(std::int64_t id) const;
    // Stores matches and their trips on a network, all in one transaction.
    void add_matches(std::int64_t network_id, const std::vector<MatchRow>& matches);

    // Saves a model, replacing one of the same name.
    void save_model(const ModelRow& model);
    std::optional<ModelRow> model(const std::string& name) const;
    std::vector<ModelRow> models() const;

    int schema_version() const;
    const std::string& path() const { return m_path; }
    sqlite3* handle() const { return m_db; }

  private:
    friend class TraceFileWriter;
    void exec(const std::string& sql) const;
    void migrate();
    sqlite3* m_db = nullptr;
    std::string m_path;
    int m_depth = 0;  // open transaction() calls
};

// One trace file written while it is read, so that an import's memory does not grow with the
// file. Inside the caller's transaction: the file's row goes in at construction, each trace at
// its first point, and points in the order they come; then the points of every trace
// whose fixes came out of time order in time order (sort_traces).
class TraceFileWriter {
  public:
    TraceFileWriter(Database& db, const TraceFileRow& file);  // db must be in a transaction
    ~TraceFileWriter();
    TraceFileWriter(const TraceFileWriter&) = delete;
    TraceFileWriter& operator=(const TraceFileWriter&) = delete;

    // The line of the trace's fix with the same time, when `p` repeats one it is given after
    // (then nothing is stored: the caller refuses the file or skips the row); else 0.
    std::size_t add(const std::string& trace, std::size_t line, const graph::GpsPoint& p);
    struct Repeat {
        std::string trace;
        std::size_t first_line;  // where the trace starts
        double t;
    };
    // After the last fix: sorts the traces that came out of order. Times they repeat are
    // returned; with drop_repeats the first fix of each time is kept and the others removed.
    std::vector<Repeat> sort_traces(bool drop_repeats);
    // The file's rows left out (--skip-bad), known only once it is read.
    void set_skipped(const std::vector<std::string>& skipped);
    std::size_t traces() const;
    std::size_t points() const;
    // Traces whose rows resume after other traces' rows: (name, the line where they resume).
    const std::vector<std::pair<std::string, std::size_t>>& resumed() const;

  private:
    struct Impl;
    std::unique_ptr<Impl> m;
};

}  // namespace routepref::store
