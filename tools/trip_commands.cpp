// routepref trips import / export / split, traces import, sample: filling the trip log,
// choosing its splits and reading it back.
#include <iostream>
#include <nlohmann/json.hpp>

#include "pipeline/imports.hpp"
#include "pipeline/network.hpp"
#include "pipeline/profile.hpp"
#include "pipeline/steps.hpp"
#include "pipeline/trip_log.hpp"
#include "store/database.hpp"
#include "tools/cli.hpp"

namespace routepref::tools {

using nlohmann::json;

namespace {

struct TripsImportArgs {
    NetworkArgs network;
    std::string db = "routepref.db";
    std::vector<std::string> files;
};

int trips_import(const TripsImportArgs& o) {
    const auto net = pipeline::load_network(o.network.net, o.network.vclass);
    store::Database db(o.db);
    auto report = pipeline::import_trip_files(db, net, o.files).to_json();
    report["db"] = o.db;
    std::cout << report.dump() << "\n";
    return 0;
}

struct TracesImportArgs {
    std::vector<std::string> files;
    pipeline::TraceImportSettings settings;
    std::string db = "routepref.db";
};

int traces_import(const TracesImportArgs& o) {
    store::Database db(o.db);
    std::cout << pipeline::import_trace_files(db, o.files, o.settings).to_json().dump(2) << "\n";
    return 0;
}

struct TripsSplitArgs {
    NetworkArgs network;
    std::string db = "routepref.db";
    pipeline::SplitSettings settings;
};

int trips_split(const TripsSplitArgs& o) {
    const auto net = pipeline::load_network(o.network.net, o.network.vclass);
    store::Database db(o.db);
    std::cout << pipeline::assign_splits(db, net, o.settings).to_json().dump() << "\n";
    return 0;
}

struct SampleArgs {
    NetworkArgs network;
    std::string db = "routepref.db";
    std::string profile;
    std::size_t trips = 1000;
    std::uint64_t seed = 1;
    double min_distance_m = 300;
};

int sample(const SampleArgs& o) {
    const auto net = pipeline::load_network(o.network.net, o.network.vclass);
    store::Database db(o.db);
    const auto report = pipeline::sample_into(db, net, pipeline::read_profile(o.profile), o.trips,
                                              o.seed, o.min_distance_m);
    std::cout << report.to_json().dump() << "\n";
    return 0;
}

struct TripsExportArgs {
    NetworkArgs network;
    std::string db = "routepref.db";
    std::string format = "geojson";
    std::size_t limit = 100;
    std::string out;  // default stdout
};

// Matched routes and the raw points they came from, side by side, as GeoJSON.
int trips_export(const TripsExportArgs& o) {
    const auto net = pipeline::load_network(o.network.net, o.network.vclass);
    const auto& g = net.graph;
    const store::Database db(o.db);
    const auto trips = db.trips(net.fingerprint);
    std::vector<json> features;
    std::size_t n = 0;
    for (const auto& t : trips) {
        if (n++ == o.limit) break;
        const auto edges = pipeline::edge_indices(g, t.edges);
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
    if (o.out.empty())
        std::cout << text;
    else
        write_file(o.out, text);
    return 0;
}

void add_traces_import(CLI::App& app, Runner& run) {
    auto* traces = app.add_subcommand("traces", "The raw GPS traces in the trip log");
    traces->require_subcommand(1);
    auto a = std::make_shared<TracesImportArgs>();
    auto* c = traces->add_subcommand("import", "Import GPS traces: CSV, GPX, SUMO FCD, Porto");
    c->add_option("files", a->files, "trace files")->required()->check(CLI::ExistingFile);
    c->add_option("--format", a->settings.format, "reader (auto: by extension and CSV header)")
        ->check(CLI::IsMember({"auto", "csv", "gpx", "fcd", "porto"}))
        ->capture_default_str();
    auto& columns = a->settings.columns;
    c->add_option("--id-column", columns.id, "CSV trace id column")->capture_default_str();
    c->add_option("--time-column", columns.time, "CSV time column (ISO 8601 or Unix s)")
        ->capture_default_str();
    c->add_option("--lat-column", columns.lat, "CSV latitude column")->capture_default_str();
    c->add_option("--lon-column", columns.lon, "CSV longitude column")->capture_default_str();
    c->add_option("--speed-column", columns.speed, "CSV speed column (m/s, optional)")
        ->capture_default_str();
    c->add_option("--heading-column", columns.heading, "CSV heading column (optional)")
        ->capture_default_str();
    c->add_flag("--skip-bad", a->settings.skip_bad, "leave out malformed rows and report them");
    add_db_option(c, a->db);
    on_parsed(c, run, a, traces_import);
}

}  // namespace

void add_trip_commands(CLI::App& app, Runner& run) {
    auto* trips = app.add_subcommand("trips", "The trip log");
    trips->require_subcommand(1);
    auto ti = std::make_shared<TripsImportArgs>();
    auto* tim = trips->add_subcommand("import", "Import trips: edge-id lines or SUMO route files");
    tim->add_option("files", ti->files, "trip files (one trip per line, or .rou.xml)")
        ->required()
        ->check(CLI::ExistingFile);
    add_network_options(tim, ti->network, true, "network the trips run on");
    add_db_option(tim, ti->db);
    on_parsed(tim, run, ti, trips_import);

    auto te = std::make_shared<TripsExportArgs>();
    auto* tex = trips->add_subcommand("export", "Matched routes beside their raw points (GeoJSON)");
    add_network_options(tex, te->network, true, "network the trips run on");
    tex->add_option("--format", te->format, "output format")
        ->check(CLI::IsMember({"geojson"}))
        ->capture_default_str();
    tex->add_option("--limit", te->limit, "trips to export")->capture_default_str();
    tex->add_option("--out", te->out, "output file (default stdout)");
    add_db_option(tex, te->db);
    on_parsed(tex, run, te, trips_export);

    auto sp = std::make_shared<TripsSplitArgs>();
    auto* spl = trips->add_subcommand(
        "split", "Reassign train / validation / test: by start time (earliest train) or by hash");
    add_network_options(spl, sp->network, true, "network the trips run on");
    spl->add_option("--by", sp->settings.by, "time: train on the past, test on the future")
        ->check(CLI::IsMember({"time", "hash"}))
        ->capture_default_str();
    spl->add_option("--validation", sp->settings.validation, "share of trips (by time)")
        ->capture_default_str();
    spl->add_option("--test", sp->settings.test, "share of trips (by time)")->capture_default_str();
    add_db_option(spl, sp->db);
    on_parsed(spl, run, sp, trips_split);

    add_traces_import(app, run);

    auto so = std::make_shared<SampleArgs>();
    auto* sa =
        app.add_subcommand("sample", "Sample trips from a profile's MaxEnt route distribution");
    add_network_options(sa, so->network, true);
    sa->add_option("--profile", so->profile, "profile JSON: {\"name\", \"weights\": {feature: w}}")
        ->required()
        ->check(CLI::ExistingFile);
    sa->add_option("--trips", so->trips, "number of trips")->capture_default_str();
    sa->add_option("--seed", so->seed, "random seed")->capture_default_str();
    sa->add_option("--min-distance", so->min_distance_m, "least origin-destination distance (m)")
        ->capture_default_str();
    add_db_option(sa, so->db);
    on_parsed(sa, run, so, sample);
}

}  // namespace routepref::tools
