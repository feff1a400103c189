// routepref plot: figures of a stored model (maps and charts) as SVG or PNG.
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "pipeline/figures.hpp"
#include "tools/cli.hpp"

namespace routepref::tools {

namespace {

struct PlotArgs {
    std::string kind;
    std::string db = "routepref.db";
    std::string model;
    std::string out;
    std::int64_t trip = 0;           // route, destination: a stored trip
    std::string from, to;            // route: or two endpoints
    double fraction = 0.5;           // destination: the share of the trip seen
    std::vector<std::string> edges;  // destination: or the trip so far, as edge ids
    std::string profile;             // weights: the true weights
    std::string report;              // eval: the report file
};

int plot(const PlotArgs& o) {
    std::string svg;
    if (o.kind == "eval") {
        std::ifstream in(o.report);
        if (!in) throw std::runtime_error(o.report + ": cannot read");
        svg = pipeline::eval_figure(nlohmann::json::parse(in));
    } else {
        if (o.model.empty()) throw std::runtime_error("plot " + o.kind + " needs --model");
        const pipeline::OpenModel m(o.db, o.model);
        const auto& g = m.network.graph;
        if (o.kind == "costs") {
            svg = pipeline::costs_figure(m);
        } else if (o.kind == "training") {
            svg = pipeline::training_figure(m.row);
        } else if (o.kind == "weights") {
            std::optional<pipeline::Profile> truth;
            if (!o.profile.empty()) truth = pipeline::read_profile(o.profile);
            svg = pipeline::weights_figure(m, truth);
        } else if (o.kind == "route") {
            if (o.trip) {
                const auto driven = pipeline::stored_trip(m, o.trip);
                svg = pipeline::route_figure(m, driven, driven.front(), driven.back());
            } else {
                if (o.from.empty() || o.to.empty())
                    throw std::runtime_error("plot route needs --trip, or --from and --to");
                svg = pipeline::route_figure(m, {}, resolve_endpoint(g, o.from, "--from").edge,
                                             resolve_endpoint(g, o.to, "--to").edge);
            }
        } else if (o.kind == "destination") {
            std::vector<graph::EdgeIndex> observed;
            if (o.trip) {
                const auto trip = pipeline::stored_trip(m, o.trip);
                const auto seen = std::max<std::size_t>(
                    1, static_cast<std::size_t>(o.fraction * static_cast<double>(trip.size())));
                observed.assign(trip.begin(), trip.begin() + static_cast<std::ptrdiff_t>(seen));
            } else if (!o.edges.empty()) {
                observed = edges_option(g, o.edges);
            } else {
                throw std::runtime_error("plot destination needs --trip or --edges");
            }
            svg = pipeline::destination_figure(m, observed);
        }
    }
    pipeline::write_figure(o.out, svg);
    std::cerr << "wrote " << o.out << "\n";
    return 0;
}

}  // namespace

void add_plot_commands(CLI::App& app, Runner& run) {
    auto a = std::make_shared<PlotArgs>();
    auto* c = app.add_subcommand("plot", "Figures of a model: maps and charts (SVG or PNG)");
    c->add_option("kind", a->kind, "costs | route | destination | training | weights | eval")
        ->required()
        ->check(CLI::IsMember({"costs", "route", "destination", "training", "weights", "eval"}));
    add_db_option(c, a->db);
    c->add_option("--model", a->model, "trained model (every kind but eval)");
    c->add_option("--out", a->out, "FILE.svg or FILE.png")->required();
    c->add_option("--trip", a->trip, "route, destination: a stored trip's id");
    c->add_option("--from", a->from, "route: EDGE_ID or LON,LAT");
    c->add_option("--to", a->to, "route: EDGE_ID or LON,LAT");
    c->add_option("--fraction", a->fraction, "destination: share of the trip seen")
        ->check(CLI::Range(0.0, 1.0));
    c->add_option("--edges", a->edges, "destination: the trip so far, comma-separated edge ids")
        ->delimiter(',');
    c->add_option("--profile", a->profile, "weights: the drivers' true profile (JSON)")
        ->check(CLI::ExistingFile);
    c->add_option("--report", a->report, "eval: an eval report (--out of routepref eval)")
        ->check(CLI::ExistingFile);
    on_parsed(c, run, a, plot);
}

}  // namespace routepref::tools
