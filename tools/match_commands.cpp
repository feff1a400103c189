// routepref match: HMM map matching. --kubicka DIR...: benchmark tracks against their own
// maps, scored by the share of the ground-truth route's length matched. --net FILE: the
// stored traces onto a network, cut into trips at stops and gaps, trips into the trip log.
#include <iomanip>
#include <iostream>

#include "importers/trace_split.hpp"
#include "matching/map_matcher.hpp"
#include "pipeline/kubicka.hpp"
#include "pipeline/network.hpp"
#include "pipeline/steps.hpp"
#include "store/database.hpp"
#include "tools/cli.hpp"

namespace routepref::tools {

namespace {

struct MatchArgs {
    std::vector<std::string> kubicka;  // benchmark track folders, or:
    NetworkArgs network;               // match the stored traces onto this network
    std::string db = "routepref.db";
    matching::MatchOptions matcher;
    importers::SplitOptions split;
    bool json = false;
};

int match(const MatchArgs& o) {
    if (!o.network.net.empty()) {
        const auto net = pipeline::load_network(o.network.net, o.network.vclass);
        store::Database db(o.db);
        const auto report = pipeline::match_stored_traces(db, net, o.matcher, o.split);
        std::cout << report.to_json().dump(2) << "\n";
        return 0;
    }
    const auto r = pipeline::match_kubicka(o.kubicka, o.matcher);
    if (o.json) {
        std::cout << r.to_json().dump(2) << "\n";
        return 0;
    }
    std::cout << std::left << std::setw(12) << "track" << std::right << std::setw(8) << "points"
              << std::setw(10) << "accuracy" << std::setw(8) << "spans"
              << "\n";
    for (const auto& t : r.tracks)
        std::cout << std::left << std::setw(12) << t.track << std::right << std::setw(8) << t.points
                  << std::setw(10) << std::setprecision(4) << std::fixed << t.accuracy()
                  << std::setw(8) << t.spans << "\n";
    std::cout << "overall accuracy " << std::setprecision(4) << r.overall_accuracy << ", "
              << std::setprecision(0) << r.points_per_second << " points/s\n";
    return 0;
}

}  // namespace

void add_match_commands(CLI::App& app, Runner& run) {
    auto a = std::make_shared<MatchArgs>();
    auto* c = app.add_subcommand("match", "Map-match GPS tracks onto the road graph (HMM)");
    c->add_option("--kubicka", a->kubicka,
                  "Kubicka benchmark track folders (NNN/NNN.nodes, .arcs, .track, .route)")
        ->check(CLI::ExistingDirectory);
    c->add_flag("--json", a->json, "machine-readable output (--kubicka)");
    add_network_options(c, a->network, false, "match the stored traces onto this network");
    add_db_option(c, a->db);
    auto& m = a->matcher;
    c->add_option("--sigma", m.sigma_m, "GPS noise sigma (m)")->capture_default_str();
    c->add_option("--beta", m.beta_m, "route vs straight-line tolerance (m)")
        ->capture_default_str();
    c->add_option("--radius", m.radius_m, "candidate radius (m)")->capture_default_str();
    c->add_option("--max-route-speed", m.max_route_speed_mps,
                  "no route between two fixes may need more than this speed (m/s)")
        ->capture_default_str();
    c->add_option("--min-move", m.min_move_m,
                  "skip points closer than this to the last used one (m)")
        ->capture_default_str();
    auto& s = a->split;
    c->add_option("--max-gap", s.max_gap_s, "cut trips at a gap longer than this (s)")
        ->capture_default_str();
    c->add_option("--max-stop", s.max_stop_s, "cut trips at a stop longer than this (s)")
        ->capture_default_str();
    c->add_option("--stop-radius", s.stop_radius_m, "a stop stays within this (m)")
        ->capture_default_str();
    c->callback([&run, a] {
        if (a->network.net.empty() == a->kubicka.empty())
            throw CLI::ValidationError("match needs exactly one of --net and --kubicka");
        run = [a] { return match(*a); };
    });
}

}  // namespace routepref::tools
