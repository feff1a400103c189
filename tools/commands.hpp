#pragma once
// The sub-commands of `routepref`. main.cpp owns the parser (CLI11); each command takes
// its validated options and returns the process exit code. Results go to stdout, progress
// and problems to stderr.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "importers/map_matcher.hpp"
#include "importers/trace_readers.hpp"
#include "importers/trace_split.hpp"
#include "sim/harness.hpp"

namespace routepref::tools {

struct NetInfoOptions {
    std::string net;
    std::string vclass = "passenger";
    std::vector<std::string> exclude_classes;  // road classes left out (e.g. service)
    bool json = false;
};
int net_info(const NetInfoOptions& o);

struct RouteOptions {
    std::string net;
    std::string vclass = "passenger";
    std::string cost = "time";  // time | length (ignored with a model)
    std::string model;          // a trained model: route by its learned costs
    std::string db = "routepref.db";
    std::string from, to;         // EDGE or LON,LAT
    std::string format = "json";  // json | geojson
    int k = 1;                    // routes to return (with a model)
};
int route(const RouteOptions& o);

}  // namespace routepref::tools

namespace routepref::tools {

struct TripsImportOptions {
    std::string net;
    std::string vclass = "passenger";
    std::string db = "routepref.db";
    std::vector<std::string> files;
};
int trips_import(const TripsImportOptions& o);

struct SampleOptions {
    std::string net;
    std::string vclass = "passenger";
    std::string db = "routepref.db";
    std::string profile;
    std::size_t trips = 1000;
    std::uint64_t seed = 1;
    double min_distance_m = 300;
};
int sample(const SampleOptions& o);

struct TrainOptions {
    std::string net;
    std::string vclass = "passenger";
    std::string db = "routepref.db";
    std::string model;
    std::vector<std::string> features;
    std::optional<double> l2;  // none: chosen on the validation split from a small grid
    int max_iterations = 200;
    int threads = 0;
};
int train(const TrainOptions& o);

struct ModelOptions {
    std::string db = "routepref.db";
    std::string action;  // list | show | export
    std::string name;
    bool json = false;
    std::string format = "json";
};
int model(const ModelOptions& o);

}  // namespace routepref::tools

namespace routepref::tools {

struct DestinationOptions {
    std::string db = "routepref.db";
    std::string model;
    std::string net;                 // default: the model's network
    std::vector<std::string> edges;  // the trip so far, as edge ids
    std::string trace;               // or a file of LON,LAT lines (first and last are snapped)
    int k = 5;
    double cell_m = 250;          // area size for grouping the mass
    std::string format = "json";  // json | geojson
};
int destination(const DestinationOptions& o);

struct EvalOptions {
    std::string db = "routepref.db";
    std::string model;
    std::string net;  // default: the model's network
    std::string trips = "test";
    bool json = false;  // the JSON on stdout instead of the table
    std::string out;    // also write the full JSON result to this file
};
int eval(const EvalOptions& o);

}  // namespace routepref::tools

namespace routepref::tools {

struct MatchOptionsCmd {
    std::vector<std::string> kubicka;  // benchmark track folders, or:
    std::string net;                   // match the stored traces onto this network
    std::string vclass = "passenger";
    std::string db = "routepref.db";
    importers::MatchOptions matcher;
    importers::SplitOptions split;
    bool json = false;
};
// With kubicka: matches benchmark tracks against their own maps; per-track and overall
// accuracy. With net: matches every stored trace not yet matched on that network and stores
// the trips.
int match(const MatchOptionsCmd& o);

struct TracesImportOptions {
    std::vector<std::string> files;
    std::string format = "auto";  // auto | csv | gpx | fcd | porto
    importers::CsvColumns columns;
    bool skip_bad = false;
    std::string db = "routepref.db";
};
// Reads GPS trace files and stores their traces and points, all files in one transaction.
int traces_import(const TracesImportOptions& o);

struct TripsExportOptions {
    std::string net;
    std::string vclass = "passenger";
    std::string db = "routepref.db";
    std::string format = "geojson";
    std::size_t limit = 100;
    std::string out;  // default stdout
};
// Matched routes and the raw points they came from, side by side, as GeoJSON.
int trips_export(const TripsExportOptions& o);

}  // namespace routepref::tools

namespace routepref::tools {

struct SimulateOptions {
    std::string net;
    std::string vclass = "passenger";
    std::string profile;
    std::string db = "routepref.db";
    std::size_t vehicles = 1000;
    std::uint64_t seed = 1;
    double min_distance_m = 500;  // least straight-line origin-destination distance
    double max_distance_m = 0;    // most (0: any); long trips on big networks train slowly
    double depart_every_s = 5;    // vehicle i departs at i * this (denser jams DRT: teleports)
    sim::NoiseModel noise;
};
// Samples routes from a profile's MaxEnt distribution, drives them in SUMO and stores the
// noisy traces in the trip log (as imported GPS would be) with the realised routes beside them.
int simulate(const SimulateOptions& o);

struct ValidateOptions {
    SimulateOptions sim;
    importers::MatchOptions matcher;
    importers::SplitOptions split;
    std::string model;         // default: "validate-" + the profile's name
    std::optional<double> l2;  // none: chosen on the validation split
    int max_iterations = 200;
    int threads = 0;
    bool json = false;
    std::string out;  // also write the JSON report here
};
// simulate -> match -> train -> evaluate against the true routes -> drive the learned and the
// shortest-time routes in SUMO next to the demonstrations. Table (or JSON) on stdout.
int validate(const ValidateOptions& o);

struct DemoOptions {
    std::string net = "/usr/share/sumo/tools/game/DRT/osm.net.xml";
    std::string profile;
    std::string db = "routepref-demo.db";  // recreated on every run
    std::size_t vehicles = 2000;
    std::uint64_t seed = 42;
};
// The main job: simulate drivers with a known profile in SUMO, match their traces, learn, and
// print what was learned next to what was put in, with route and destination accuracy.
int demo(const DemoOptions& o);

}  // namespace routepref::tools
