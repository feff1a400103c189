// routepref: the command-line tool. Parsing and validation live here (CLI11 generates the
// help); each sub-command is one library call in tools/*_commands.cpp.
//
// The same file builds two binaries. `routepref-sim` (ROUTEPREF_SIMULATION defined) also has
// the sub-commands that run SUMO (simulate, validate, demo) and links libsumo; `routepref`
// does not link it (libsumo costs every process 0.2 s and 60 MB of shared libraries) and
// hands those sub-commands to routepref-sim beside it.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cerrno>
#include <cstring>
#include <exception>
#include <filesystem>
#include <functional>
#include <iostream>

#include "tools/commands.hpp"

using namespace routepref::tools;

namespace {

[[maybe_unused]] const char* const kSimulationCommands[] = {"simulate", "validate", "demo"};

#ifndef ROUTEPREF_SIMULATION
// Runs routepref-sim from this binary's folder with the same arguments; returns only on error.
int run_simulation_binary(char** argv) {
    std::error_code ec;
    const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
    const auto sim = (ec ? std::filesystem::path(argv[0]) : self).parent_path() / "routepref-sim";
    execv(sim.c_str(), argv);
    std::cerr << "routepref: " << argv[1] << " runs in " << sim.string()
              << ", which could not be started: " << std::strerror(errno) << "\n";
    return 1;
}
#endif

}  // namespace

int main(int argc, char** argv) {
#ifndef ROUTEPREF_SIMULATION
    for (const char* c : kSimulationCommands)
        if (argc > 1 && std::strcmp(argv[1], c) == 0) return run_simulation_binary(argv);
#endif
    CLI::App app{"routepref: learn drivers' route preferences from the routes they drove"};
    app.set_version_flag("--version", "routepref 0.1.0");
    app.require_subcommand(1);
    std::function<int()> run;

    NetInfoOptions info;
    auto* ni = app.add_subcommand("net-info", "Counts, length, bounding box, components, features");
    ni->add_option("--net", info.net, "network file (.net.xml, .net.xml.gz)")
        ->required()
        ->check(CLI::ExistingFile);
    ni->add_option("--vclass", info.vclass, "vehicle class whose edges are kept")
        ->capture_default_str();
    ni->add_option("--exclude-class", info.exclude_classes, "leave out a road class (repeatable)");
    ni->add_flag("--json", info.json, "machine-readable output");
    ni->callback([&] { run = [&] { return net_info(info); }; });

    RouteOptions ro;
    auto* rt = app.add_subcommand(
        "route", "Fastest, shortest or most likely route(s) between two edges or points");
    rt->add_option("--net", ro.net, "network file (default with --model: the model's own)")
        ->check(CLI::ExistingFile);
    rt->add_option("--vclass", ro.vclass, "vehicle class")->capture_default_str();
    rt->add_option("--cost", ro.cost, "what to minimise")
        ->check(CLI::IsMember({"time", "length"}))
        ->capture_default_str();
    rt->add_option("--from", ro.from, "origin: EDGE or LON,LAT")->required();
    rt->add_option("--to", ro.to, "destination: EDGE or LON,LAT")->required();
    rt->add_option("--format", ro.format, "json (route with GeoJSON inside) or geojson")
        ->check(CLI::IsMember({"json", "geojson"}))
        ->capture_default_str();
    rt->add_option("--model", ro.model, "route by a trained model's learned costs");
    rt->add_option("-k", ro.k, "number of distinct routes (with --model)")
        ->check(CLI::PositiveNumber)
        ->capture_default_str();
    rt->add_option("--db", ro.db, "database")->capture_default_str();
    rt->callback([&] { run = [&] { return route(ro); }; });

    auto* trips = app.add_subcommand("trips", "The trip log");
    trips->require_subcommand(1);
    TripsImportOptions ti;
    auto* tim = trips->add_subcommand("import", "Import trips: edge-id lines or SUMO route files");
    tim->add_option("files", ti.files, "trip files (one trip per line, or .rou.xml)")
        ->required()
        ->check(CLI::ExistingFile);
    tim->add_option("--net", ti.net, "network the trips run on")
        ->required()
        ->check(CLI::ExistingFile);
    tim->add_option("--vclass", ti.vclass, "vehicle class")->capture_default_str();
    tim->add_option("--db", ti.db, "database")->capture_default_str();
    tim->callback([&] { run = [&] { return trips_import(ti); }; });

    SampleOptions so;
    auto* sa =
        app.add_subcommand("sample", "Sample trips from a profile's MaxEnt route distribution");
    sa->add_option("--net", so.net, "network file")->required()->check(CLI::ExistingFile);
    sa->add_option("--profile", so.profile, "profile JSON: {\"name\", \"weights\": {feature: w}}")
        ->required()
        ->check(CLI::ExistingFile);
    sa->add_option("--trips", so.trips, "number of trips")->capture_default_str();
    sa->add_option("--seed", so.seed, "random seed")->capture_default_str();
    sa->add_option("--min-distance", so.min_distance_m, "least origin-destination distance (m)")
        ->capture_default_str();
    sa->add_option("--vclass", so.vclass, "vehicle class")->capture_default_str();
    sa->add_option("--db", so.db, "database")->capture_default_str();
    sa->callback([&] { run = [&] { return sample(so); }; });

    TrainOptions tr;
    auto* tra =
        app.add_subcommand("train", "Learn feature weights from the stored trips (MaxEnt IRL)");
    tra->add_option("--net", tr.net, "network file")->required()->check(CLI::ExistingFile);
    tra->add_option("--model", tr.model, "name to store the model under")->required();
    tra->add_option("--features", tr.features, "comma-separated feature names")->delimiter(',');
    tra->add_option("--l2", tr.l2, "L2 weight (default: chosen on the validation split)");
    tra->add_option("--max-iterations", tr.max_iterations, "L-BFGS-B iterations")
        ->capture_default_str();
    tra->add_option("--threads", tr.threads, "threads (0: all cores)")->capture_default_str();
    tra->add_option("--vclass", tr.vclass, "vehicle class")->capture_default_str();
    tra->add_option("--db", tr.db, "database")->capture_default_str();
    tra->callback([&] { run = [&] { return train(tr); }; });

    ModelOptions mo;
    auto* mod = app.add_subcommand("model", "List, show or export trained models");
    mod->add_option("action", mo.action, "list | show | export")
        ->required()
        ->check(CLI::IsMember({"list", "show", "export"}));
    mod->add_option("name", mo.name, "model name (show, export)");
    mod->add_flag("--json", mo.json, "machine-readable output");
    mod->add_option("--format", mo.format, "export format")
        ->check(CLI::IsMember({"json", "sumo-weights"}))
        ->capture_default_str();
    mod->add_option("--db", mo.db, "database")->capture_default_str();
    mod->callback([&] {
        if (mo.action != "list" && mo.name.empty())
            throw CLI::ValidationError("model " + mo.action + " needs NAME");
        run = [&] { return model(mo); };
    });

    DestinationOptions dso;
    auto* dst =
        app.add_subcommand("destination", "Where is this trip going? Posterior over destinations");
    dst->add_option("--model", dso.model, "trained model")->required();
    dst->add_option("--edges", dso.edges, "the trip so far: comma-separated edge ids")
        ->delimiter(',');
    dst->add_option("--trace", dso.trace, "or a file of LON,LAT lines")->check(CLI::ExistingFile);
    dst->add_option("-k", dso.k, "destinations and areas to list")
        ->check(CLI::PositiveNumber)
        ->capture_default_str();
    dst->add_option("--cell", dso.cell_m, "area size (m)")
        ->check(CLI::PositiveNumber)
        ->capture_default_str();
    dst->add_option("--format", dso.format, "json or geojson")
        ->check(CLI::IsMember({"json", "geojson"}))
        ->capture_default_str();
    dst->add_option("--net", dso.net, "network (default: the model's)")->check(CLI::ExistingFile);
    dst->add_option("--db", dso.db, "database")->capture_default_str();
    dst->callback([&] { run = [&] { return destination(dso); }; });

    EvalOptions ev;
    auto* evc =
        app.add_subcommand("eval", "Held-out route and destination metrics against baselines");
    evc->add_option("--model", ev.model, "trained model")->required();
    evc->add_option("--trips", ev.trips, "split to evaluate on")
        ->check(CLI::IsMember({"train", "validation", "test"}))
        ->capture_default_str();
    evc->add_flag("--json", ev.json, "the full result as JSON instead of the table");
    evc->add_option("--out", ev.out, "also write the full result as JSON to this file");
    evc->add_option("--net", ev.net, "network (default: the model's)")->check(CLI::ExistingFile);
    evc->add_option("--db", ev.db, "database")->capture_default_str();
    evc->callback([&] { run = [&] { return eval(ev); }; });

    MatchOptionsCmd mt;
    auto* mat = app.add_subcommand("match", "Map-match GPS tracks onto the road graph (HMM)");
    mat->add_option("--kubicka", mt.kubicka,
                    "Kubicka benchmark track folders (NNN/NNN.nodes, .arcs, .track, .route)")
        ->check(CLI::ExistingDirectory);
    mat->add_flag("--json", mt.json, "machine-readable output (--kubicka)");
    mat->add_option("--net", mt.net, "match the stored traces onto this network")
        ->check(CLI::ExistingFile);
    mat->add_option("--vclass", mt.vclass, "vehicle class")->capture_default_str();
    mat->add_option("--db", mt.db, "database")->capture_default_str();
    mat->add_option("--sigma", mt.matcher.sigma_m, "GPS noise sigma (m)")->capture_default_str();
    mat->add_option("--beta", mt.matcher.beta_m, "route vs straight-line tolerance (m)")
        ->capture_default_str();
    mat->add_option("--radius", mt.matcher.radius_m, "candidate radius (m)")->capture_default_str();
    mat->add_option("--min-move", mt.matcher.min_move_m,
                    "skip points closer than this to the last used one (m)")
        ->capture_default_str();
    mat->add_option("--max-gap", mt.split.max_gap_s, "cut trips at a gap longer than this (s)")
        ->capture_default_str();
    mat->add_option("--max-stop", mt.split.max_stop_s, "cut trips at a stop longer than this (s)")
        ->capture_default_str();
    mat->add_option("--stop-radius", mt.split.stop_radius_m, "a stop stays within this (m)")
        ->capture_default_str();
    mat->callback([&] {
        if (mt.net.empty() == mt.kubicka.empty())
            throw CLI::ValidationError("match needs exactly one of --net and --kubicka");
        run = [&] { return match(mt); };
    });

    auto* traces = app.add_subcommand("traces", "The raw GPS traces in the trip log");
    traces->require_subcommand(1);
    TracesImportOptions tri;
    auto* trim = traces->add_subcommand("import", "Import GPS traces: CSV, GPX, SUMO FCD, Porto");
    trim->add_option("files", tri.files, "trace files")->required()->check(CLI::ExistingFile);
    trim->add_option("--format", tri.format, "reader (auto: by extension and CSV header)")
        ->check(CLI::IsMember({"auto", "csv", "gpx", "fcd", "porto"}))
        ->capture_default_str();
    trim->add_option("--id-column", tri.columns.id, "CSV trace id column")->capture_default_str();
    trim->add_option("--time-column", tri.columns.time, "CSV time column (ISO 8601 or Unix s)")
        ->capture_default_str();
    trim->add_option("--lat-column", tri.columns.lat, "CSV latitude column")->capture_default_str();
    trim->add_option("--lon-column", tri.columns.lon, "CSV longitude column")
        ->capture_default_str();
    trim->add_option("--speed-column", tri.columns.speed, "CSV speed column (m/s, optional)")
        ->capture_default_str();
    trim->add_option("--heading-column", tri.columns.heading, "CSV heading column (optional)")
        ->capture_default_str();
    trim->add_flag("--skip-bad", tri.skip_bad, "leave out malformed rows and report them");
    trim->add_option("--db", tri.db, "database")->capture_default_str();
    trim->callback([&] { run = [&] { return traces_import(tri); }; });

    TripsExportOptions tex;
    auto* texp =
        trips->add_subcommand("export", "Matched routes beside their raw points (GeoJSON)");
    texp->add_option("--net", tex.net, "network the trips run on")
        ->required()
        ->check(CLI::ExistingFile);
    texp->add_option("--format", tex.format, "output format")
        ->check(CLI::IsMember({"geojson"}))
        ->capture_default_str();
    texp->add_option("--limit", tex.limit, "trips to export")->capture_default_str();
    texp->add_option("--out", tex.out, "output file (default stdout)");
    texp->add_option("--vclass", tex.vclass, "vehicle class")->capture_default_str();
    texp->add_option("--db", tex.db, "database")->capture_default_str();
    texp->callback([&] { run = [&] { return trips_export(tex); }; });

#ifdef ROUTEPREF_SIMULATION
    // Options shared by simulate and validate.
    auto simulation_options = [](CLI::App* c, SimulateOptions& so) {
        c->add_option("--net", so.net, "SUMO network (.net.xml)")
            ->required()
            ->check(CLI::ExistingFile);
        c->add_option("--profile", so.profile, "the drivers' true weights (profile JSON)")
            ->required()
            ->check(CLI::ExistingFile);
        c->add_option("--vehicles", so.vehicles, "vehicles (trips) to simulate")
            ->capture_default_str();
        c->add_option("--seed", so.seed, "seed of routes, SUMO and noise")->capture_default_str();
        c->add_option("--min-distance", so.min_distance_m, "least origin-destination distance (m)")
            ->capture_default_str();
        c->add_option("--max-distance", so.max_distance_m,
                      "most origin-destination distance (m, 0: any)")
            ->capture_default_str();
        c->add_option("--depart-every", so.depart_every_s, "seconds between departures")
            ->capture_default_str();
        c->add_option("--sigma", so.noise.sigma_m, "GPS noise per axis (m)")->capture_default_str();
        c->add_option("--period", so.noise.period_s, "seconds between GPS fixes")
            ->capture_default_str();
        c->add_option("--dropout", so.noise.dropout, "probability a fix is lost")
            ->check(CLI::Range(0.0, 1.0))
            ->capture_default_str();
        c->add_option("--vclass", so.vclass, "vehicle class")->capture_default_str();
        c->add_option("--db", so.db, "database")->capture_default_str();
    };
    SimulateOptions sio;
    auto* simc = app.add_subcommand(
        "simulate", "Drive routes sampled from a profile in SUMO; noisy traces into the trip log");
    simulation_options(simc, sio);
    simc->callback([&] { run = [&] { return simulate(sio); }; });

    ValidateOptions vao;
    vao.sim.vehicles = 2000;
    vao.sim.db = "routepref-validate.db";
    auto* val = app.add_subcommand(
        "validate", "simulate -> match -> train -> evaluate, and drive the learned routes in SUMO");
    simulation_options(val, vao.sim);
    val->add_option("--model", vao.model, "model name (default validate-PROFILE)");
    val->add_option("--threads", vao.threads, "training threads (0: all cores)")
        ->capture_default_str();
    val->add_option("--l2", vao.l2, "L2 weight (default: chosen on the validation split)");
    val->add_option("--max-iterations", vao.max_iterations, "L-BFGS-B iterations")
        ->capture_default_str();
    val->add_flag("--json", vao.json, "the report as JSON instead of the table");
    val->add_option("--out", vao.out, "also write the JSON report to this file");
    val->callback([&] { run = [&] { return validate(vao); }; });

    DemoOptions de;
    auto* dem = app.add_subcommand(
        "demo", "Simulate drivers with a known profile in SUMO, match, learn, compare");
    dem->add_option("--profile", de.profile, "the drivers' true weights (profile JSON)")
        ->required()
        ->check(CLI::ExistingFile);
    dem->add_option("--net", de.net, "SUMO network")
        ->check(CLI::ExistingFile)
        ->capture_default_str();
    dem->add_option("--vehicles", de.vehicles, "drivers to simulate")->capture_default_str();
    dem->add_option("--seed", de.seed, "random seed")->capture_default_str();
    dem->add_option("--db", de.db, "database (recreated)")->capture_default_str();
    dem->callback([&] { run = [&] { return demo(de); }; });

#else
    std::string footer = "Run by routepref-sim (SUMO, libsumo):";
    for (const char* c : kSimulationCommands) footer += std::string(" ") + c;
    app.footer(footer + " (see routepref-sim --help)");
#endif

    CLI11_PARSE(app, argc, argv);
    try {
        return run();
    } catch (const std::exception& e) {
        std::cerr << "routepref: " << e.what() << "\n";
        return 1;
    }
}
