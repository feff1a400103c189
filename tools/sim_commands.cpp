// routepref simulate / validate / demo: drivers with known preferences in SUMO (libsumo),
// through the validation experiment of sim/validation.hpp. These commands print its report.
#include <cstdio>
#include <iomanip>
#include <iostream>

#include "pipeline/figures.hpp"
#include "pipeline/network.hpp"
#include "pipeline/profile.hpp"
#include "sim/validation.hpp"
#include "store/database.hpp"
#include "tools/cli.hpp"

namespace routepref::tools {

namespace {

struct SimulateArgs {
    NetworkArgs network;
    std::string profile;
    std::string db = "routepref.db";
    sim::SimulationPlan plan;
};

int simulate(const SimulateArgs& o) {
    const auto net = pipeline::load_network(o.network.net, o.network.vclass);
    store::Database db(o.db);
    const auto s = sim::simulate_into(db, net, pipeline::read_profile(o.profile), o.plan);
    std::cout << s.to_json().dump(2) << "\n";
    return 0;
}

void print_weights(const sim::ValidationReport& r) {
    std::cout << std::left << std::setw(20) << "feature" << std::right << std::setw(10) << "true"
              << std::setw(10) << "learned\n";
    for (std::size_t i = 0; i < r.features.size(); ++i)
        std::cout << std::left << std::setw(20) << r.features[i] << std::right << std::fixed
                  << std::setprecision(3) << std::setw(10) << r.truth[i] << std::setw(10)
                  << r.learned[i] << "\n";
    std::cout << "\ncosine(learned, true)  " << std::setprecision(4) << r.cosine << "\n";
}

void print_routes(const sim::ValidationReport& r) {
    std::cout << "\nroutes of the held-out trips (true routes, "
              << "distance match = share of the true route's length)\n"
              << std::left << std::setw(16) << "method" << std::right << std::setw(12)
              << "dist.match" << std::setw(8) << ">=90%" << std::setw(8) << "exact\n";
    for (const auto& m : r.routes)
        std::cout << std::left << std::setw(16) << m.method << std::right << std::setprecision(3)
                  << std::setw(12) << m.distance_match << std::setw(8) << m.share_90 << std::setw(8)
                  << m.exact << "\n";
    if (!r.destinations_error.empty()) {
        std::cout << "\ndestinations not evaluated: " << r.destinations_error << "\n";
        return;
    }
    std::cout << "\ndestinations after half of each held-out trip\n"
              << std::left << std::setw(16) << "method" << std::right << std::setw(8) << "top-1"
              << std::setw(8) << "top-5" << std::setw(12) << "error (m)\n";
    for (const auto& d : r.destinations) {
        std::cout << std::left << std::setw(16) << d.method << std::right << std::setprecision(3);
        print_share(d.top1, 8);
        print_share(d.top5, 8);
        std::cout << std::setw(11) << std::setprecision(0) << d.mean_error_m << "\n";
    }
}

struct ValidateArgs {
    SimulateArgs sim;
    sim::ValidationSettings settings;
    ReportArgs report;
    std::string figures;  // a directory for the figures, or none
};

// The run's figures next to its report (pipeline/figures.hpp); names on stderr.
void write_figures(const std::string& dir, const std::string& db, const std::string& model,
                   const pipeline::Profile& truth, const nlohmann::json& report) {
    if (dir.empty()) return;
    const pipeline::OpenModel m(db, model);
    for (const auto& f : pipeline::write_model_figures(dir, m, truth, report))
        std::cerr << "wrote " << f << "\n";
}

int validate(const ValidateArgs& o) {
    const auto net = pipeline::load_network(o.sim.network.net, o.sim.network.vclass);
    const auto p = pipeline::read_profile(o.sim.profile);
    store::Database db(o.sim.db);
    auto settings = o.settings;
    settings.simulation = o.sim.plan;
    const auto r = sim::validate(db, net, p, settings);
    write_figures(o.figures, o.sim.db, r.training.model.name, p, r.to_json());
    if (emit_json(o.report, r.to_json())) return 0;
    std::cout << "routepref validate: profile '" << p.name << "' on " << net.path << "\n"
              << r.simulation.stored << " simulated traces (" << r.noise.sigma_m
              << " m noise, every " << r.noise.period_s << " s), " << std::fixed
              << std::setprecision(3) << r.true_length_matched
              << " of the true routes' length matched; training " << r.training.status << "\n\n";
    print_weights(r);
    print_routes(r);
    std::cout << "\ndriven in SUMO (test trips)\n"
              << std::left << std::setw(16) << "routes" << std::right << std::setw(10) << "arrived"
              << std::setw(18) << "mean time (s)\n";
    const std::pair<const char*, const std::optional<sim::Driven>*> driven[] = {
        {"demonstrations", &r.driven_demonstrations},
        {"learned", &r.driven_learned},
        {"shortest_time", &r.driven_shortest_time}};
    for (const auto& [name, d] : driven)
        std::cout << std::left << std::setw(16) << name << std::right << std::setw(10)
                  << (*d)->arrived << std::setw(17) << std::setprecision(1)
                  << (*d)->mean_travel_time_s << "\n";
    std::cout << "\nverdict: the learned preferences "
              << (r.reproduces_drivers ? "reproduce" : "do NOT reproduce") << " the drivers'";
    for (const auto& why : r.reasons) std::cout << "; " << why;
    std::cout << "\n";
    return r.reproduces_drivers ? 0 : 2;
}

struct DemoArgs {
    std::string net = "/usr/share/sumo/tools/game/DRT/osm.net.xml";
    std::string profile;
    std::string db = "routepref-demo.db";  // recreated on every run
    std::size_t vehicles = 2000;
    std::uint64_t seed = 42;
    std::string figures;
};

// The main job: simulate drivers with a known profile in SUMO, match their traces, learn, and
// print what was learned next to what was put in, with route and destination accuracy.
int demo(const DemoArgs& o) {
    for (const char* ext : {"", "-wal", "-shm"}) std::remove((o.db + ext).c_str());
    const auto net = pipeline::load_network(o.net, "passenger");
    const auto p = pipeline::read_profile(o.profile);
    store::Database db(o.db);
    sim::ValidationSettings s;
    s.simulation.vehicles = o.vehicles;
    s.simulation.seed = o.seed;
    s.model = "demo";
    s.drive_again = false;
    const auto r = sim::validate(db, net, p, s);
    write_figures(o.figures, o.db, s.model, p, r.to_json());
    std::cout << "routepref demo: " << r.simulation.stored << " drivers with profile '" << p.name
              << "' simulated in SUMO on " << o.net << "\nGPS every " << r.noise.period_s
              << " s with " << r.noise.sigma_m << " m noise; map matching found " << std::fixed
              << std::setprecision(3) << r.true_length_matched << " of the true routes' length\n"
              << "training: " << r.training.status << " after " << r.training.iterations
              << " iterations, l2 " << std::setprecision(1) << r.training.model.l2 << "\n\n";
    print_weights(r);
    print_routes(r);
    std::cout << "\nstate in " << o.db << "\n";
    return 0;
}

// Options shared by simulate and validate.
void add_simulation_options(CLI::App* c, SimulateArgs& a) {
    add_network_options(c, a.network, true, "SUMO network (.net.xml)");
    c->add_option("--profile", a.profile, "the drivers' true weights (profile JSON)")
        ->required()
        ->check(CLI::ExistingFile);
    auto& p = a.plan;
    c->add_option("--vehicles", p.vehicles, "vehicles (trips) to simulate")->capture_default_str();
    c->add_option("--seed", p.seed, "seed of routes, SUMO and noise")->capture_default_str();
    c->add_option("--min-distance", p.min_distance_m, "least origin-destination distance (m)")
        ->capture_default_str();
    c->add_option("--max-distance", p.max_distance_m,
                  "most origin-destination distance (m, 0: any)")
        ->capture_default_str();
    c->add_option("--depart-every", p.depart_every_s, "seconds between departures")
        ->capture_default_str();
    c->add_option("--sigma", p.noise.sigma_m, "GPS noise per axis (m)")->capture_default_str();
    c->add_option("--period", p.noise.period_s, "seconds between GPS fixes")->capture_default_str();
    c->add_option("--dropout", p.noise.dropout, "probability a fix is lost")
        ->check(CLI::Range(0.0, 1.0))
        ->capture_default_str();
    add_db_option(c, a.db);
}

}  // namespace

void add_sim_commands(CLI::App& app, Runner& run) {
    auto si = std::make_shared<SimulateArgs>();
    auto* simc = app.add_subcommand(
        "simulate", "Drive routes sampled from a profile in SUMO; noisy traces into the trip log");
    add_simulation_options(simc, *si);
    on_parsed(simc, run, si, simulate);

    auto va = std::make_shared<ValidateArgs>();
    va->sim.plan.vehicles = 2000;
    va->sim.db = "routepref-validate.db";
    auto* val = app.add_subcommand(
        "validate", "simulate -> match -> train -> evaluate, and drive the learned routes in SUMO");
    add_simulation_options(val, va->sim);
    auto& s = va->settings;
    val->add_option("--model", s.model, "model name (default validate-PROFILE)");
    val->add_option("--threads", s.threads, "training threads (0: all cores)")
        ->capture_default_str();
    val->add_option("--l2", s.l2, "L2 weight (default: chosen on the validation split)");
    val->add_option("--max-iterations", s.max_iterations, "L-BFGS-B iterations")
        ->capture_default_str();
    add_report_options(val, va->report);
    val->add_option("--figures", va->figures, "write the run's figures (SVG) into this directory");
    on_parsed(val, run, va, validate);

    auto de = std::make_shared<DemoArgs>();
    auto* dem = app.add_subcommand(
        "demo", "Simulate drivers with a known profile in SUMO, match, learn, compare");
    dem->add_option("--profile", de->profile, "the drivers' true weights (profile JSON)")
        ->required()
        ->check(CLI::ExistingFile);
    dem->add_option("--net", de->net, "SUMO network")
        ->check(CLI::ExistingFile)
        ->capture_default_str();
    dem->add_option("--vehicles", de->vehicles, "drivers to simulate")->capture_default_str();
    dem->add_option("--seed", de->seed, "random seed")->capture_default_str();
    add_db_option(dem, de->db, "database (recreated)");
    dem->add_option("--figures", de->figures, "write the run's figures (SVG) into this directory");
    on_parsed(dem, run, de, demo);
}

}  // namespace routepref::tools
