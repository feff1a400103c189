#include "store/database.hpp"

#include <sqlite3.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <nlohmann/json.hpp>
#include <thread>
#include <unordered_map>

namespace routepref::store {

namespace {

// How long a write waits for another process's write to end: 60 s, or
// ROUTEPREF_BUSY_TIMEOUT_MS.
int busy_timeout_ms() {
    const char* v = std::getenv("ROUTEPREF_BUSY_TIMEOUT_MS");
    return v && *v ? std::atoi(v) : 60000;
}

BusyError busy_error(sqlite3* db) {
    return BusyError(std::string(sqlite3_db_filename(db, "main")) +
                     ": database is busy: another process kept it locked for more than " +
                     std::to_string(busy_timeout_ms() / 1000.0).substr(0, 4) +
                     " s; nothing was changed, run the step again");
}

StoreError full_error(sqlite3* db) {
    return StoreError(std::string(sqlite3_db_filename(db, "main")) + ": the disk is full (" +
                      sqlite3_errmsg(db) +
                      "); nothing of this step was stored, what was stored before is kept");
}

StoreError corrupt_error(sqlite3* db) {
    return StoreError(std::string(sqlite3_db_filename(db, "main")) + ": " + sqlite3_errmsg(db) +
                      ": not a routepref database, or a corrupt one; it is left as it is");
}

// RAII prepared statement with typed binds.
class Statement {
  public:
    Statement(sqlite3* db, const char* sql) : m_db(db) {
        if (sqlite3_prepare_v2(db, sql, -1, &m_stmt, nullptr) != SQLITE_OK)
            throw StoreError(std::string("SQL error: ") + sqlite3_errmsg(db) + " in: " + sql);
    }
    ~Statement() { sqlite3_finalize(m_stmt); }
    Statement(const Statement&) = delete;
    Statement& operator=(const Statement&) = delete;

    Statement& bind(int i, const std::string& s) {
        check(sqlite3_bind_text(m_stmt, i, s.data(), static_cast<int>(s.size()), SQLITE_TRANSIENT));
        return *this;
    }
    Statement& bind(int i, std::int64_t v) {
        check(sqlite3_bind_int64(m_stmt, i, v));
        return *this;
    }
    Statement& bind(int i, double v) {
        check(sqlite3_bind_double(m_stmt, i, v));
        return *this;
    }
    Statement& bind_blob(int i, const void* data, std::size_t n) {
        check(sqlite3_bind_blob(m_stmt, i, data, static_cast<int>(n), SQLITE_TRANSIENT));
        return *this;
    }
    Statement& bind_null(int i) {
        check(sqlite3_bind_null(m_stmt, i));
        return *this;
    }
    // True while there is a row.
    bool step() {
        const int rc = sqlite3_step(m_stmt);
        if (rc == SQLITE_ROW) return true;
        if (rc == SQLITE_DONE) return false;
        if ((rc & 0xff) == SQLITE_BUSY || (rc & 0xff) == SQLITE_LOCKED) throw busy_error(m_db);
        if ((rc & 0xff) == SQLITE_CORRUPT || rc == SQLITE_NOTADB) throw corrupt_error(m_db);
        if ((rc & 0xff) == SQLITE_FULL) throw full_error(m_db);
        throw StoreError(std::string("SQL error: ") + sqlite3_errmsg(m_db));
    }
    void reset() {
        sqlite3_reset(m_stmt);
        sqlite3_clear_bindings(m_stmt);
    }
    std::int64_t integer(int c) const { return sqlite3_column_int64(m_stmt, c); }
    double real(int c) const { return sqlite3_column_double(m_stmt, c); }
    bool is_null(int c) const { return sqlite3_column_type(m_stmt, c) == SQLITE_NULL; }
    std::string text(int c) const {
        const auto* p = sqlite3_column_text(m_stmt, c);
        return p ? std::string(reinterpret_cast<const char*>(p), sqlite3_column_bytes(m_stmt, c))
                 : std::string();
    }
    std::vector<double> doubles(int c) const {
        const auto n = static_cast<std::size_t>(sqlite3_column_bytes(m_stmt, c));
        std::vector<double> v(n / sizeof(double));
        if (n) std::memcpy(v.data(), sqlite3_column_blob(m_stmt, c), v.size() * sizeof(double));
        return v;
    }

  private:
    void check(int rc) {
        if (rc != SQLITE_OK)
            throw StoreError(std::string("SQL bind error: ") + sqlite3_errmsg(m_db));
    }
    sqlite3* m_db;
    sqlite3_stmt* m_stmt = nullptr;
};

// Migrations, one per version step; migration i takes user_version i to i + 1.
const char* const kMigrations[] = {
    R"(CREATE TABLE networks (
         id INTEGER PRIMARY KEY,
         path TEXT NOT NULL,
         fingerprint TEXT NOT NULL UNIQUE,
         edges INTEGER NOT NULL,
         transitions INTEGER NOT NULL,
         added TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%SZ', 'now')));
       CREATE TABLE trips (
         id INTEGER PRIMARY KEY,
         network_id INTEGER NOT NULL REFERENCES networks(id),
         edges TEXT NOT NULL,          -- JSON array of edge ids
         times TEXT,                   -- JSON array of entry times (s) or NULL
         source TEXT NOT NULL,
         split TEXT NOT NULL CHECK (split IN ('train', 'validation', 'test')),
         added TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%SZ', 'now')));
       CREATE INDEX trips_by_network ON trips(network_id, split);
       CREATE INDEX trips_by_source ON trips(source);
       CREATE TABLE models (
         id INTEGER PRIMARY KEY,
         name TEXT NOT NULL UNIQUE,
         network_fingerprint TEXT NOT NULL,
         network_path TEXT NOT NULL,
         features TEXT NOT NULL,       -- JSON array of feature names
         weights BLOB NOT NULL,        -- little-endian IEEE doubles, one per feature
         l2 REAL NOT NULL,
         metrics TEXT NOT NULL,        -- JSON object
         created TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%SZ', 'now')));)",
    // 2: the GPS trip log. Raw traces and their points as imported, with provenance; each
    // matching of a trace onto a network; matched trips are ordinary trips that point back.
    R"(CREATE TABLE trace_files (
         id INTEGER PRIMARY KEY,
         path TEXT NOT NULL,
         content_hash TEXT NOT NULL UNIQUE,
         reader TEXT NOT NULL,
         skipped TEXT NOT NULL,        -- JSON array of "FILE:LINE: what" left out (--skip-bad)
         added TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%SZ', 'now')));
       CREATE TABLE traces (
         id INTEGER PRIMARY KEY,
         file_id INTEGER NOT NULL REFERENCES trace_files(id),
         name TEXT NOT NULL,
         line INTEGER NOT NULL,
         truth_edges TEXT,             -- JSON array of the edges actually driven, when known
         UNIQUE (file_id, name));
       CREATE TABLE points (
         trace_id INTEGER NOT NULL REFERENCES traces(id),
         seq INTEGER NOT NULL,
         t REAL NOT NULL,              -- seconds (Unix time for real data)
         lon REAL NOT NULL,
         lat REAL NOT NULL,
         speed REAL,                   -- m/s, when the file has it
         heading REAL,                 -- degrees clockwise from north, when the file has it
         PRIMARY KEY (trace_id, seq)) WITHOUT ROWID;
       CREATE TABLE matches (
         id INTEGER PRIMARY KEY,
         trace_id INTEGER NOT NULL REFERENCES traces(id),
         network_id INTEGER NOT NULL REFERENCES networks(id),
         matcher TEXT NOT NULL,        -- JSON object: the matcher's parameters
         unmatched TEXT NOT NULL,      -- JSON array of [first, last] point ranges
         breaks INTEGER NOT NULL,
         outliers INTEGER NOT NULL,
         added TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%SZ', 'now')),
         UNIQUE (trace_id, network_id));
       ALTER TABLE trips ADD COLUMN match_id INTEGER REFERENCES matches(id);
       ALTER TABLE trips ADD COLUMN first_point INTEGER;
       ALTER TABLE trips ADD COLUMN last_point INTEGER;
       ALTER TABLE trips ADD COLUMN exit_times TEXT;  -- JSON array (s), matched trips only
       ALTER TABLE trips ADD COLUMN confidence REAL;)",
    // 3: the vehicle class a model was trained for: its edge set, and so its network, depends
    // on it. Models stored before were all trained for passenger cars.
    R"(ALTER TABLE models ADD COLUMN vclass TEXT NOT NULL DEFAULT 'passenger';)",
    // 4: the profile each sampled draw came from, so that the same name and seed with other
    // weights is recognised as another draw, not as one already stored.
    R"(CREATE TABLE samples (
         source TEXT PRIMARY KEY,      -- the trips' source
         profile TEXT NOT NULL);       -- JSON: {"name", "features", "weights"})",
    // 5: which learner made a model (baselines/learner.hpp), and the parameters of learners
    // whose model is not, or not only, weights per feature (the Markov model's counts).
    // Models stored before were all MaxEnt.
    R"(ALTER TABLE models ADD COLUMN learner TEXT NOT NULL DEFAULT 'maxent';
       ALTER TABLE models ADD COLUMN parameters TEXT NOT NULL DEFAULT '{}';)",
};
static_assert(std::size(kMigrations) == Database::kSchemaVersion);

// Runs "INSERT INTO points (trace_id, seq, t, lon, lat, speed, heading)" for one fix; a
// speed or heading the file did not give (NaN) is NULL.
void insert_point(Statement& add, std::int64_t trace_id, std::int64_t seq,
                  const graph::GpsPoint& p) {
    add.bind(1, trace_id).bind(2, seq).bind(3, p.t).bind(4, p.lon).bind(5, p.lat);
    if (std::isnan(p.speed))
        add.bind_null(6);
    else
        add.bind(6, p.speed);
    if (std::isnan(p.heading))
        add.bind_null(7);
    else
        add.bind(7, p.heading);
    add.step();
    add.reset();
}

// Times as the store keeps them (a JSON array). JSON has no NaN or infinity, and a null in a
// stored trip would break every later read of the log, so a non-finite time is refused here,
// before anything is written.
std::string times_json(const std::vector<double>& times, const std::string& source) {
    for (double t : times)
        if (!std::isfinite(t))
            throw StoreError("trip from '" + source + "': time " + std::to_string(t) +
                             " is not finite; nothing was stored");
    return nlohmann::json(times).dump();
}

}  // namespace

std::string split_for(const std::string& key) {
    std::uint64_t h = 14695981039346656037ull;
    for (unsigned char c : key) h = (h ^ c) * 1099511628211ull;
    // splitmix64 finaliser: the low digit of FNV alone is poorly mixed
    h ^= h >> 30, h *= 0xbf58476d1ce4e5b9ull, h ^= h >> 27, h *= 0x94d049bb133111ebull,
        h ^= h >> 31;
    const auto bucket = h % 10;
    return bucket < 8 ? "train" : bucket == 8 ? "validation" : "test";
}

Database::Database(const std::string& path) : m_path(path) {
    if (sqlite3_open_v2(path.c_str(), &m_db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr) !=
        SQLITE_OK) {
        const std::string msg = m_db ? sqlite3_errmsg(m_db) : "out of memory";
        sqlite3_close(m_db);
        throw StoreError(path + ": cannot open database: " + msg);
    }
    sqlite3_busy_timeout(m_db, busy_timeout_ms());
    try {
        // The first read finds a file that is not a database, or a corrupt header, before
        // anything is written; corrupt pages further in are reported when they are read.
        exec("PRAGMA foreign_keys = ON");
        // Switching to WAL and the first reads of a database another connection is creating
        // can be refused as busy without SQLite's busy handler being asked: retried here for
        // as long as the handler would wait.
        const auto give_up =
            std::chrono::steady_clock::now() + std::chrono::milliseconds(busy_timeout_ms());
        for (;;) {
            try {
                schema_version();
                exec("PRAGMA journal_mode = WAL");
                migrate();
                break;
            } catch (const BusyError&) {
                if (std::chrono::steady_clock::now() > give_up) throw;
                std::this_thread::sleep_for(std::chrono::milliseconds(20));
            }
        }
    } catch (...) {
        sqlite3_close(m_db);
        throw;
    }
}

Database::~Database() { sqlite3_close(m_db); }

void Database::exec(const std::string& sql) const {
    char* err = nullptr;
    const int rc = sqlite3_exec(m_db, sql.c_str(), nullptr, nullptr, &err);
    if (rc != SQLITE_OK) {
        const std::string msg = err ? err : "unknown error";
        sqlite3_free(err);
        if ((rc & 0xff) == SQLITE_BUSY || (rc & 0xff) == SQLITE_LOCKED) throw busy_error(m_db);
        if ((rc & 0xff) == SQLITE_CORRUPT || rc == SQLITE_NOTADB) throw corrupt_error(m_db);
        if ((rc & 0xff) == SQLITE_FULL) throw full_error(m_db);
        throw StoreError(m_path + ": " + msg);
    }
}

int Database::schema_version() const {
    Statement s(m_db, "PRAGMA user_version");
    s.step();
    return static_cast<int>(s.integer(0));
}

void Database::migrate() {
    auto refuse_newer = [&](int version) {
        if (version > kSchemaVersion)
            throw StoreError(m_path + ": database schema version " + std::to_string(version) +
                             " is newer than this routepref understands (" +
                             std::to_string(kSchemaVersion) + "); it is left as it is");
    };
    refuse_newer(schema_version());
    if (schema_version() == kSchemaVersion) return;
    // The version is read again inside the write transaction: two processes that open a new
    // database at once both see version 0 outside it, and the second would otherwise run
    // the first migration again ("table networks already exists").
    transaction([&] {
        const int version = schema_version();
        refuse_newer(version);
        for (int v = version; v < kSchemaVersion; ++v) {
            exec(kMigrations[v]);
            exec("PRAGMA user_version = " + std::to_string(v + 1));
        }
    });
}

void Database::transaction(const std::function<void()>& f) {
    if (m_depth > 0) {  // inside an outer transaction, which commits or rolls back for all
        f();
        return;
    }
    exec("BEGIN IMMEDIATE");
    ++m_depth;
    try {
        f();
        --m_depth;
        exec("COMMIT");
    } catch (...) {
        m_depth = 0;
        sqlite3_exec(m_db, "ROLLBACK", nullptr, nullptr, nullptr);
        throw;
    }
}

std::int64_t Database::network(const std::string& path, const std::string& fingerprint,
                               std::size_t edges, std::size_t transitions) {
    std::int64_t id = 0;
    transaction([&] {
        Statement find(m_db, "SELECT id FROM networks WHERE fingerprint = ?");
        find.bind(1, fingerprint);
        if (find.step()) {
            id = find.integer(0);
            return;
        }
        Statement add(
            m_db,
            "INSERT INTO networks (path, fingerprint, edges, transitions) VALUES (?, ?, ?, ?)");
        add.bind(1, path).bind(2, fingerprint).bind(3, static_cast<std::int64_t>(edges));
        add.bind(4, static_cast<std::int64_t>(transitions));
        add.step();
        id = sqlite3_last_insert_rowid(m_db);
    });
    return id;
}

std::size_t Database::add_trips(std::int64_t network_id, const std::vector<TripRow>& trips) {
    transaction([&] {
        Statement add(
            m_db,
            "INSERT INTO trips (network_id, edges, times, source, split) VALUES (?, ?, ?, ?, ?)");
        for (const auto& t : trips) {
            add.bind(1, network_id).bind(2, nlohmann::json(t.edges).dump());
            if (t.times.empty())
                add.bind_null(3);
            else
                add.bind(3, times_json(t.times, t.source));
            add.bind(4, t.source).bind(5, t.split);
            add.step();
            add.reset();
        }
    });
    return trips.size();
}

void Database::set_splits(const std::vector<std::pair<std::int64_t, std::string>>& splits) {
    transaction([&] {
        Statement set(m_db, "UPDATE trips SET split = ? WHERE id = ?");
        for (const auto& [id, split] : splits) {
            if (split != "train" && split != "validation" && split != "test")
                throw StoreError("trip " + std::to_string(id) + ": split '" + split +
                                 "' is none of train, validation, test");
            set.bind(1, split).bind(2, id);
            set.step();
            if (sqlite3_changes(m_db) != 1)
                throw StoreError("trip " + std::to_string(id) + " is not stored");
            set.reset();
        }
    });
}

std::vector<TripRow> Database::trips(const std::string& fingerprint, const std::string& split,
                                     std::int64_t first_id, std::int64_t end_id) const {
    // with the split named, SQLite walks trips_by_network (network, split, id) over the ids
    // asked for, in order; (? = '' OR split = ?) would have it walk all the network's trips
    const std::string sql =
        std::string(
            "SELECT t.id, t.edges, t.times, t.source, t.split, m.trace_id, t.first_point, "
            "t.last_point, t.exit_times, t.confidence FROM trips t JOIN networks n ON n.id = "
            "t.network_id LEFT JOIN matches m ON m.id = t.match_id WHERE n.fingerprint = ?1 AND "
            "t.id >= ?2 AND t.id < ?3") +
        (split.empty() ? "" : " AND t.split = ?4") + " ORDER BY t.id";
    Statement q(m_db, sql.c_str());
    q.bind(1, fingerprint).bind(2, first_id).bind(3, end_id);
    if (!split.empty()) q.bind(4, split);
    std::vector<TripRow> out;
    while (q.step()) {
        TripRow r;
        r.id = q.integer(0);
        r.edges = nlohmann::json::parse(q.text(1)).get<std::vector<std::string>>();
        if (!q.is_null(2)) r.times = nlohmann::json::parse(q.text(2)).get<std::vector<double>>();
        r.source = q.text(3);
        r.split = q.text(4);
        if (!q.is_null(5)) {
            r.trace_id = q.integer(5);
            r.first_point = static_cast<std::size_t>(q.integer(6));
            r.last_point = static_cast<std::size_t>(q.integer(7));
            r.exit_times = nlohmann::json::parse(q.text(8)).get<std::vector<double>>();
            r.confidence = q.real(9);
        }
        out.push_back(std::move(r));
    }
    return out;
}

std::vector<std::int64_t> Database::trip_shares(const std::string& fingerprint,
                                                const std::string& split, std::size_t parts) const {
    if (parts == 0) throw std::invalid_argument("trip_shares: no parts");
    // one statement: the ids of one snapshot of the store
    const std::string sql =
        std::string(
            "SELECT t.id FROM trips t JOIN networks n ON n.id = t.network_id WHERE "
            "n.fingerprint = ?1") +
        (split.empty() ? "" : " AND t.split = ?2") + " ORDER BY t.id";
    Statement q(m_db, sql.c_str());
    q.bind(1, fingerprint);
    if (!split.empty()) q.bind(2, split);
    std::vector<std::int64_t> ids;
    while (q.step()) ids.push_back(q.integer(0));
    const std::size_t n = ids.size();
    const std::int64_t end = n == 0 ? 0 : ids.back() + 1;
    std::vector<std::int64_t> bounds(parts + 1, end);
    // share i: the positions [n i / parts, n (i + 1) / parts)
    for (std::size_t i = 0; i < parts; ++i)
        if (n * i / parts < n) bounds[i] = ids[n * i / parts];
    return bounds;
}

bool Database::has_trace_file(const std::string& content_hash) const {
    Statement find(m_db, "SELECT 1 FROM trace_files WHERE content_hash = ?");
    find.bind(1, content_hash);
    return find.step();
}

bool Database::add_trace_file(const TraceFileRow& file, const std::vector<TraceRow>& traces) {
    bool added = false;
    transaction([&] {
        if (has_trace_file(file.content_hash)) return;
        Statement add_file(m_db,
                           "INSERT INTO trace_files (path, content_hash, reader, skipped) "
                           "VALUES (?, ?, ?, ?)");
        add_file.bind(1, file.path).bind(2, file.content_hash).bind(3, file.reader);
        add_file.bind(4, nlohmann::json(file.skipped).dump());
        add_file.step();
        const std::int64_t file_id = sqlite3_last_insert_rowid(m_db);
        Statement add_trace(
            m_db, "INSERT INTO traces (file_id, name, line, truth_edges) VALUES (?, ?, ?, ?)");
        Statement add_point(m_db,
                            "INSERT INTO points (trace_id, seq, t, lon, lat, speed, heading) "
                            "VALUES (?, ?, ?, ?, ?, ?, ?)");
        for (const auto& t : traces) {
            add_trace.bind(1, file_id).bind(2, t.name).bind(3, static_cast<std::int64_t>(t.line));
            if (t.truth_edges.empty())
                add_trace.bind_null(4);
            else
                add_trace.bind(4, nlohmann::json(t.truth_edges).dump());
            add_trace.step();
            add_trace.reset();
            const std::int64_t trace_id = sqlite3_last_insert_rowid(m_db);
            for (std::size_t k = 0; k < t.points.size(); ++k) {
                const auto& p = t.points[k];
                if (!std::isfinite(p.t) || !std::isfinite(p.lon) || !std::isfinite(p.lat))
                    throw StoreError(file.path + ": trace '" + t.name + "' point " +
                                     std::to_string(k) + " is not finite; nothing was stored");
                insert_point(add_point, trace_id, static_cast<std::int64_t>(k), p);
            }
        }
        added = true;
    });
    return added;
}

namespace {
constexpr const char* kTraceColumns =
    "SELECT tr.id, tr.name, tr.line, tr.truth_edges, f.path FROM traces tr "
    "JOIN trace_files f ON f.id = tr.file_id";

std::vector<TraceRow> read_traces(sqlite3* db, Statement& q, bool with_points) {
    std::vector<TraceRow> out;
    while (q.step()) {
        TraceRow r;
        r.id = q.integer(0);
        r.name = q.text(1);
        r.line = static_cast<std::size_t>(q.integer(2));
        if (!q.is_null(3))
            r.truth_edges = nlohmann::json::parse(q.text(3)).get<std::vector<std::string>>();
        r.file = q.text(4);
        out.push_back(std::move(r));
    }
    if (!with_points) return out;
    Statement pts(db,
                  "SELECT t, lon, lat, speed, heading FROM points WHERE trace_id = ? ORDER BY seq");
    constexpr double kNone = std::numeric_limits<double>::quiet_NaN();
    for (auto& r : out) {
        pts.bind(1, r.id);
        while (pts.step())
            r.points.push_back({pts.real(1), pts.real(2), pts.real(0),
                                pts.is_null(3) ? kNone : pts.real(3),
                                pts.is_null(4) ? kNone : pts.real(4)});
        pts.reset();
    }
    return out;
}
}  // namespace

std::vector<TraceRow> Database::traces(std::int64_t unmatched_on_network, bool with_points) const {
    Statement q(m_db, (std::string(kTraceColumns) +
                       " WHERE ? = 0 OR NOT EXISTS (SELECT 1 FROM matches m WHERE "
                       "m.trace_id = tr.id AND m.network_id = ?) ORDER BY tr.id")
                          .c_str());
    q.bind(1, unmatched_on_network).bind(2, unmatched_on_network);
    return read_traces(m_db, q, with_points);
}

std::optional<TraceRow> Database::trace(std::int64_t id) const {
    Statement q(m_db, (std::string(kTraceColumns) + " WHERE tr.id = ?").c_str());
    q.bind(1, id);
    auto rows = read_traces(m_db, q, true);
    if (rows.empty()) return std::nullopt;
    return std::move(rows.front());
}

void Database::add_matches(std::int64_t network_id, const std::vector<MatchRow>& matches) {
    transaction([&] {
        Statement add_match(m_db,
                            "INSERT INTO matches (trace_id, network_id, matcher, unmatched, "
                            "breaks, outliers) VALUES (?, ?, ?, ?, ?, ?)");
        Statement add_trip(m_db,
                           "INSERT INTO trips (network_id, edges, times, source, split, match_id, "
                           "first_point, last_point, exit_times, confidence) "
                           "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
        for (const auto& m : matches) {
            add_match.bind(1, m.trace_id).bind(2, network_id).bind(3, m.matcher_json);
            add_match.bind(4, nlohmann::json(m.unmatched).dump());
            add_match.bind(5, static_cast<std::int64_t>(m.breaks));
            add_match.bind(6, static_cast<std::int64_t>(m.outliers));
            add_match.step();
            add_match.reset();
            const std::int64_t match_id = sqlite3_last_insert_rowid(m_db);
            for (const auto& t : m.trips) {
                add_trip.bind(1, network_id).bind(2, nlohmann::json(t.edges).dump());
                add_trip.bind(3, times_json(t.times, t.source)).bind(4, t.source);
                add_trip.bind(5, t.split).bind(6, match_id);
                add_trip.bind(7, static_cast<std::int64_t>(t.first_point));
                add_trip.bind(8, static_cast<std::int64_t>(t.last_point));
                add_trip.bind(9, times_json(t.exit_times, t.source)).bind(10, t.confidence);
                add_trip.step();
                add_trip.reset();
            }
        }
    });
}

bool Database::has_source_prefix(const std::string& prefix) const {
    if (prefix.empty() || static_cast<unsigned char>(prefix.back()) == 0xff)
        throw StoreError("has_source_prefix: a prefix needs a last byte below 0xff");
    // sources in [prefix, prefix with its last byte + 1): a range on trips_by_source
    std::string upper = prefix;
    upper.back() = static_cast<char>(upper.back() + 1);
    Statement q(m_db, "SELECT 1 FROM trips WHERE source >= ? AND source < ? LIMIT 1");
    q.bind(1, prefix).bind(2, upper);
    return q.step();
}

std::optional<std::string> Database::sample_profile(const std::string& source) const {
    Statement q(m_db, "SELECT profile FROM samples WHERE source = ?");
    q.bind(1, source);
    if (!q.step()) return std::nullopt;
    return q.text(0);
}

void Database::record_sample(const std::string& source, const std::string& profile_json) {
    transaction([&] {
        Statement add(m_db, "INSERT OR REPLACE INTO samples (source, profile) VALUES (?, ?)");
        add.bind(1, source).bind(2, profile_json);
        add.step();
    });
}

bool Database::has_source(const std::string& source) const {
    Statement q(m_db, "SELECT 1 FROM trips WHERE source = ? LIMIT 1");
    q.bind(1, source);
    return q.step();
}

void Database::save_model(const ModelRow& m) {
    if (m.features.size() != m.weights.size())
        throw StoreError("model '" + m.name + "': features and weights differ in number");
    transaction([&] {
        Statement del(m_db, "DELETE FROM models WHERE name = ?");
        del.bind(1, m.name);
        del.step();
        Statement add(m_db,
                      "INSERT INTO models (name, network_fingerprint, network_path, vclass, "
                      "features, weights, l2, metrics, learner, parameters) "
                      "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
        add.bind(1, m.name).bind(2, m.network_fingerprint).bind(3, m.network_path);
        add.bind(4, m.vclass).bind(5, nlohmann::json(m.features).dump());
        add.bind_blob(6, m.weights.data(), m.weights.size() * sizeof(double));
        add.bind(7, m.l2).bind(8, m.metrics_json).bind(9, m.learner).bind(10, m.parameters_json);
        add.step();
    });
}

namespace {
ModelRow read_model(const Statement& q) {
    ModelRow m;
    m.name = q.text(0);
    m.network_fingerprint = q.text(1);
    m.network_path = q.text(2);
    m.vclass = q.text(3);
    m.features = nlohmann::json::parse(q.text(4)).get<std::vector<std::string>>();
    m.weights = q.doubles(5);
    m.l2 = q.real(6);
    m.metrics_json = q.text(7);
    m.created = q.text(8);
    m.learner = q.text(9);
    m.parameters_json = q.text(10);
    return m;
}
constexpr const char* kModelColumns =
    "SELECT name, network_fingerprint, network_path, vclass, features, weights, l2, metrics, "
    "created, learner, parameters FROM models";
}  // namespace

std::optional<ModelRow> Database::model(const std::string& name) const {
    Statement q(m_db, (std::string(kModelColumns) + " WHERE name = ?").c_str());
    q.bind(1, name);
    if (!q.step()) return std::nullopt;
    return read_model(q);
}

std::vector<ModelRow> Database::models() const {
    Statement q(m_db, (std::string(kModelColumns) + " ORDER BY name").c_str());
    std::vector<ModelRow> out;
    while (q.step()) out.push_back(read_model(q));
    return out;
}

struct TraceFileWriter::Impl {
    struct State {
        std::int64_t id;
        std::size_t first_line, last_line;
        std::int64_t next_seq = 0;
        double last_t;
        bool sorted = true, resumed = false;
    };
    sqlite3* handle;
    std::int64_t file_id = 0;
    Statement add_trace, add_point;
    std::unordered_map<std::string, State> traces;
    const State* previous = nullptr;
    std::size_t points = 0;
    std::vector<std::pair<std::string, std::size_t>> resumed;
    std::vector<std::string> unsorted;  // in the order found

    explicit Impl(sqlite3* h)
        : handle(h),
          add_trace(h, "INSERT INTO traces (file_id, name, line) VALUES (?, ?, ?)"),
          add_point(h,
                    "INSERT INTO points (trace_id, seq, t, lon, lat, speed, heading) "
                    "VALUES (?, ?, ?, ?, ?, ?, ?)") {}
};

TraceFileWriter::TraceFileWriter(Database& db, const TraceFileRow& file)
    : m(std::make_unique<Impl>(db.handle())) {
    if (db.m_depth == 0) throw StoreError("TraceFileWriter needs an open transaction");
    // Fixes of interleaved traces land all over the points table: a larger page cache (128
    // MiB, SQLite's default is 2 MiB) keeps its working set in memory. Memory stays bounded.
    db.exec("PRAGMA cache_size = -131072");
    Statement add_file(db.handle(),
                       "INSERT INTO trace_files (path, content_hash, reader, skipped) "
                       "VALUES (?, ?, ?, ?)");
    add_file.bind(1, file.path).bind(2, file.content_hash).bind(3, file.reader);
    add_file.bind(4, nlohmann::json(file.skipped).dump());
    add_file.step();
    m->file_id = sqlite3_last_insert_rowid(db.handle());
}

TraceFileWriter::~TraceFileWriter() {
    sqlite3_exec(m->handle, "PRAGMA cache_size = -2000", nullptr, nullptr, nullptr);
}

std::size_t TraceFileWriter::add(const std::string& trace, std::size_t line,
                                 const graph::GpsPoint& p) {
    if (!std::isfinite(p.t) || !std::isfinite(p.lon) || !std::isfinite(p.lat))
        throw StoreError("trace '" + trace + "': a fix that is not finite; nothing was stored");
    auto it = m->traces.find(trace);
    if (it == m->traces.end()) {
        m->add_trace.bind(1, m->file_id).bind(2, trace).bind(3, static_cast<std::int64_t>(line));
        m->add_trace.step();
        m->add_trace.reset();
        it = m->traces
                 .emplace(trace, Impl::State{sqlite3_last_insert_rowid(m->handle), line, line, 0,
                                             p.t, true, false})
                 .first;
    } else {
        auto& s = it->second;
        if (p.t == s.last_t) return s.last_line;
        if (m->previous != &s && !s.resumed) {
            s.resumed = true;
            m->resumed.emplace_back(trace, line);
        }
        if (p.t < s.last_t && s.sorted) {
            s.sorted = false;
            m->unsorted.push_back(trace);
        }
    }
    auto& s = it->second;
    insert_point(m->add_point, s.id, s.next_seq++, p);
    s.last_t = std::max(s.last_t, p.t);
    s.last_line = line;
    m->previous = &s;
    ++m->points;
    return 0;
}

std::vector<TraceFileWriter::Repeat> TraceFileWriter::sort_traces(bool drop_repeats) {
    std::vector<Repeat> repeats;
    sqlite3* h = m->handle;
    Statement find(h,
                   "SELECT t, count(*) FROM points WHERE trace_id = ? GROUP BY t "
                   "HAVING count(*) > 1 ORDER BY t");
    Statement drop(h,
                   "DELETE FROM points WHERE trace_id = ?1 AND t = ?2 AND seq > (SELECT min(seq) "
                   "FROM points WHERE trace_id = ?1 AND t = ?2)");
    // New positions by time, ties in arrival order; negative first so that no two rows share
    // a key on the way.
    Statement renumber(h,
                       "UPDATE points SET seq = -1 - r.position FROM (SELECT seq AS old, "
                       "row_number() OVER (ORDER BY t, seq) - 1 AS position FROM points WHERE "
                       "trace_id = ?1) AS r WHERE points.trace_id = ?1 AND points.seq = r.old");
    Statement flip(h, "UPDATE points SET seq = -1 - seq WHERE trace_id = ?");
    for (const auto& name : m->unsorted) {
        const auto& s = m->traces.at(name);
        find.bind(1, s.id);
        std::vector<double> times;
        while (find.step()) times.push_back(find.real(0));
        find.reset();
        for (double t : times) {
            repeats.push_back({name, s.first_line, t});
            if (!drop_repeats) continue;
            drop.bind(1, s.id).bind(2, t);
            drop.step();
            drop.reset();
            m->points -= static_cast<std::size_t>(sqlite3_changes(h));
        }
        renumber.bind(1, s.id);
        renumber.step();
        renumber.reset();
        flip.bind(1, s.id);
        flip.step();
        flip.reset();
    }
    return repeats;
}

void TraceFileWriter::set_skipped(const std::vector<std::string>& skipped) {
    Statement set(m->handle, "UPDATE trace_files SET skipped = ? WHERE id = ?");
    set.bind(1, nlohmann::json(skipped).dump()).bind(2, m->file_id);
    set.step();
}

std::size_t TraceFileWriter::traces() const { return m->traces.size(); }
std::size_t TraceFileWriter::points() const { return m->points; }
const std::vector<std::pair<std::string, std::size_t>>& TraceFileWriter::resumed() const {
    return m->resumed;
}

}  // namespace routepref::store
