#pragma once
// What the sub-commands share: how each registers itself, the options most of them take
// (--db, --net/--vclass, --json/--out) and the output forms (route JSON, GeoJSON, files).
// Command-line argument structs are named *Args, apart from the libraries' option structs.
// Results go to stdout, progress and problems to stderr.
#include <CLI/CLI.hpp>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "graph/road_graph.hpp"
#include "pipeline/answers.hpp"
#include "pipeline/steps.hpp"
#include "store/database.hpp"

namespace routepref::tools {

// What the parsed command line runs; the chosen sub-command's callback sets it.
using Runner = std::function<int()>;
// Adds a group of sub-commands to the app.
using Registration = void (*)(CLI::App& app, Runner& run);

// Sets `run` to call `command(*args)` when sub-command `c` is chosen.
template <class Args>
void on_parsed(CLI::App* c, Runner& run, std::shared_ptr<Args> args, int (*command)(const Args&)) {
    c->callback([&run, args, command] { run = [args, command] { return command(*args); }; });
}

void add_db_option(CLI::App* c, std::string& db, const std::string& help = "database");

struct NetworkArgs {
    std::string net;
    std::string vclass = "passenger";
};
// --net (required or not) and --vclass.
void add_network_options(CLI::App* c, NetworkArgs& a, bool required,
                         const std::string& help = "network file (.net.xml, .osm, .osm.pbf)");

struct ReportArgs {
    bool json = false;  // the report as JSON on stdout instead of the table
    std::string out;    // also write the JSON report to this file
};
void add_report_options(CLI::App* c, ReportArgs& a);
// Writes the JSON to a.out if given; prints it and returns true if a.json.
bool emit_json(const ReportArgs& a, const nlohmann::json& report);

// A share in a table column of this width at the stream's precision, "-" where there is none.
void print_share(const std::optional<double>& share, int width);

// Writes text to a file, throwing naming it when that fails.
void write_file(const std::string& path, const std::string& text);

// A stored model as JSON: what `train` prints and `model show --json` shows.
nlohmann::json model_json(const store::ModelRow& m);

// At the start of main: has malloc keep freed memory for the next allocation instead of
// handing it back to the kernel, and take its memory from the kernel in 2 MB pages. Every
// likelihood evaluation frees and makes again arrays of the factors' size (72 MB each on the
// 300k-edge grid); from mmap they came back as fresh pages, each zeroed on its first touch: on
// that grid 0.35 s of every reverse pass, and with this a one-process training 20 % shorter
// (docs/scaling.md). The peak grows little (on the grid 1.43 GB against 1.36). The 2 MB pages
// (transparent huge pages, which glibc asks for with its tunable glibc.malloc.hugetlb=1, read
// only when a program starts: so the program starts itself again once with it set, unless
// GLIBC_TUNABLES already sets it) cut the page faults: on the grid loading the network takes
// half the time, and a two-process training a quarter less (docs/scaling.md).
void tune_malloc(char** argv);

// `train`'s options, shared by routepref and routepref-mpi.
struct TrainArgs {
    NetworkArgs network;
    std::string db = "routepref.db";
    pipeline::TrainSettings settings;
};
void add_train_options(CLI::App* c, TrainArgs& a);

// --edges ID,ID,... -> edges of g; throws naming an unknown id.
std::vector<graph::EdgeIndex> edges_option(const graph::RoadGraph& g,
                                           const std::vector<std::string>& ids);

using pipeline::Endpoint;
// "EDGE_ID" or "LON,LAT" (snapped to the nearest edge). Throws std::runtime_error.
Endpoint resolve_endpoint(const graph::RoadGraph& g, const std::string& text,
                          const std::string& option);

using pipeline::geojson_collection;
using pipeline::route_feature;
using pipeline::route_json;

// The sub-command groups, one per tools/*_commands.cpp.
void add_net_commands(CLI::App& app, Runner& run);      // net-info, route
void add_trip_commands(CLI::App& app, Runner& run);     // trips, traces, sample
void add_match_commands(CLI::App& app, Runner& run);    // match
void add_model_commands(CLI::App& app, Runner& run);    // train, model
void add_predict_commands(CLI::App& app, Runner& run);  // destination, eval
void add_serve_commands(CLI::App& app, Runner& run);    // serve
void add_plot_commands(CLI::App& app, Runner& run);     // plot
void add_sim_commands(CLI::App& app, Runner& run);      // simulate, validate, demo (routepref-sim)

}  // namespace routepref::tools
