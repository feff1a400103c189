#pragma once
// The SQLite store that is the default everywhere: networks (path, content fingerprint),
// trips (edge id sequences, optional times, source, split) and models (features, weights,
// l2, metrics, network fingerprint). The schema is versioned with PRAGMA user_version and
// migrated in code; every write runs in one transaction, so a failed or interrupted write
// leaves the database as it was. The store knows trips and models, not algorithms.
#include <cstdint>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

struct sqlite3;

namespace routepref::store {

class StoreError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

struct TripRow {
    std::int64_t id = 0;
    std::vector<std::string> edges;  // edge ids, origin first
    std::vector<double> times;       // entry time per edge (s), or empty
    std::string source;              // where the trip came from (file, "sample:...")
    std::string split = "train";     // train | validation | test
};

struct ModelRow {
    std::string name;
    std::string network_fingerprint;
    std::string network_path;
    std::vector<std::string> features;
    std::vector<double> weights;  // stored as raw IEEE doubles: bit-for-bit round trip
    double l2 = 0;
    std::string metrics_json = "{}";
    std::string created;  // set by the database (UTC)
};

// Trips are split by a hash of their key: 80 % train, 10 % validation, 10 % test.
std::string split_for(const std::string& key);

class Database {
  public:
    static constexpr int kSchemaVersion = 1;

    // Opens (creating if needed) and migrates to kSchemaVersion. Refuses a newer schema.
    explicit Database(const std::string& path);
    ~Database();
    Database(const Database&) = delete;
    Database& operator=(const Database&) = delete;

    // Runs f inside BEGIN IMMEDIATE ... COMMIT; rolls back and rethrows on any exception.
    void transaction(const std::function<void()>& f);

    // The id of the network with this fingerprint, inserting it if new.
    std::int64_t network(const std::string& path, const std::string& fingerprint, std::size_t edges,
                         std::size_t transitions);
    // Adds trips of a network in one transaction; returns how many were added.
    std::size_t add_trips(std::int64_t network_id, const std::vector<TripRow>& trips);
    // Trips of the network with this fingerprint, in insertion order; split "" means all.
    std::vector<TripRow> trips(const std::string& fingerprint, const std::string& split = "") const;
    // Whether any trip with this source is stored (imports are idempotent by source).
    bool has_source(const std::string& source) const;

    // Saves a model, replacing one of the same name.
    void save_model(const ModelRow& model);
    std::optional<ModelRow> model(const std::string& name) const;
    std::vector<ModelRow> models() const;

    int schema_version() const;
    sqlite3* handle() const { return m_db; }

  private:
    void exec(const std::string& sql) const;
    void migrate();
    sqlite3* m_db = nullptr;
    std::string m_path;
};

}  // namespace routepref::store
