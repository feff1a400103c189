// routepref destination: where is this trip going? routepref eval: held-out route and
// destination metrics of a model against baselines.
#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>

#include "baselines/learner.hpp"
#include "matching/map_matcher.hpp"
#include "pipeline/answers.hpp"
#include "pipeline/evaluation.hpp"
#include "pipeline/model.hpp"
#include "predict/destination.hpp"
#include "tools/cli.hpp"

namespace routepref::tools {

using graph::EdgeIndex;
using nlohmann::json;

namespace {

struct DestinationArgs {
    std::string db = "routepref.db";
    std::string model;
    std::string net;                 // default: the model's network
    std::vector<std::string> edges;  // the trip so far, as edge ids
    std::string trace;               // or a file of LON,LAT lines (first and last are snapped)
    int k = 5;
    double cell_m = 250;          // area size for grouping the mass
    std::string format = "json";  // json | geojson
};

// The trip so far: edge ids, or a file of LON,LAT lines matched onto the network.
std::vector<EdgeIndex> observed_edges(const graph::RoadGraph& g, const DestinationArgs& o) {
    if (!o.edges.empty()) return edges_option(g, o.edges);
    std::ifstream in(o.trace);
    if (!in) throw std::runtime_error(o.trace + ": cannot open trace");
    std::vector<graph::GpsPoint> fixes;
    std::string line;
    for (std::size_t n = 1; std::getline(in, line); ++n) {
        line = line.substr(0, line.find('#'));
        std::erase_if(line, [](char c) { return c == ' ' || c == '\t' || c == '\r'; });
        if (line.empty()) continue;
        const auto at = graph::parse_lonlat(line);
        if (!at || !std::isfinite(at->lon) || !std::isfinite(at->lat))
            throw std::runtime_error(o.trace + ":" + std::to_string(n) + ": expected LON,LAT");
        fixes.push_back({at->lon, at->lat, 0});
    }
    if (fixes.empty()) throw std::runtime_error(o.trace + ": no points");
    if (!g.geo_referenced())
        throw std::runtime_error(o.trace + ": the network is not geo-referenced; use --edges");
    try {
        return pipeline::observed_from_fixes(matching::MapMatcher(g), fixes);
    } catch (const std::invalid_argument& e) {
        throw std::runtime_error(o.trace + ": " + e.what());
    }
}

int destination(const DestinationArgs& o) {
    if (o.edges.empty() == o.trace.empty())
        throw std::runtime_error("give the trip so far with exactly one of --edges and --trace");
    const pipeline::OpenModel m(o.db, o.model, o.net);
    const auto& g = m.network.graph;
    const predict::DestinationPredictor predictor(g, m.path_sums(), m.prior());
    const auto answer =
        pipeline::destination_answer(g, predictor, observed_edges(g, o), o.k, o.cell_m);
    std::cout << (o.format == "geojson" ? answer["geojson"] : answer).dump(2) << "\n";
    return 0;
}

struct EvalArgs {
    std::string db = "routepref.db";
    std::string model;
    std::vector<std::string> learners;  // or: train these and compare them
    std::string net;                    // default: the model's network
    std::string vclass = "passenger";
    std::string split = "test";
    std::vector<std::string> features;  // for --learners (empty: the default ones)
    int threads = 0;
    ReportArgs report;
};

void print_route_row(const predict::RouteMetrics& route, std::optional<double> seconds) {
    std::cout << std::left << std::setw(20) << route.method << std::right << std::setprecision(3)
              << std::setw(10) << route.distance_match << std::setw(10) << route.share_90
              << std::setw(10) << route.exact << std::setw(11);
    if (route.nll_per_trip)
        std::cout << *route.nll_per_trip;
    else
        std::cout << "-";
    if (seconds) std::cout << std::setprecision(1) << std::setw(11) << *seconds;
    std::cout << "\n";
}

int eval_learners(const EvalArgs& o) {
    if (o.net.empty()) throw std::runtime_error("eval --learners needs --net");
    const auto net = pipeline::load_network(o.net, o.vclass);
    store::Database db(o.db);
    pipeline::TrainSettings settings;
    settings.features = o.features;
    settings.threads = o.threads;
    const auto r = pipeline::compare_learners(db, net, o.learners, settings, o.split);
    if (emit_json(o.report, r.to_json())) return 0;
    std::cout << "routes (" << r.trips << " " << r.split << " trips; learners trained on "
              << r.train_trips << " train trips)\n"
              << std::left << std::setw(20) << "learner" << std::right << std::setw(10)
              << "dist.match" << std::setw(10) << ">=90%" << std::setw(10) << "exact"
              << std::setw(11) << "NLL/trip" << std::setw(11) << "train (s)"
              << "\n"
              << std::fixed;
    for (const auto& l : r.learners) print_route_row(l.routes, l.train_seconds);
    for (const auto& b : r.baselines) print_route_row(b, std::nullopt);
    return 0;
}

int eval(const EvalArgs& o) {
    if (o.model.empty() == o.learners.empty())
        throw std::runtime_error("give exactly one of --model and --learners");
    if (!o.learners.empty()) return eval_learners(o);
    const pipeline::OpenModel m(o.db, o.model, o.net);
    const auto r = pipeline::evaluate_model(m, o.split);
    if (emit_json(o.report, r.to_json())) return 0;
    std::cout << "routes (" << r.trips << " " << r.split << " trips)\n"
              << std::left << std::setw(20) << "method" << std::right << std::setw(10)
              << "dist.match" << std::setw(10) << ">=90%" << std::setw(10) << "exact"
              << std::setw(12) << "NLL/trip\n";
    std::cout << std::fixed;
    for (const auto& route : r.routes) print_route_row(route, std::nullopt);
    if (!r.not_evaluated.empty()) {
        std::cout << "\nnot evaluated: " << r.not_evaluated << "\n";
        return 0;
    }
    std::cout << "\ndestinations\n"
              << std::left << std::setw(10) << "observed" << std::setw(10) << "method" << std::right
              << std::setw(8) << "top-1" << std::setw(8) << "top-5" << std::setw(14) << "error (m)"
              << "\n";
    for (const auto& d : r.destinations) {
        std::cout << std::left << std::setw(10)
                  << (std::to_string(static_cast<int>(d.fraction * 100)) + " %") << std::setw(10)
                  << d.method << std::right << std::setprecision(3);
        print_share(d.top1, 8);
        print_share(d.top5, 8);
        std::cout << std::setprecision(0) << std::setw(14) << d.mean_error_m << "\n";
    }
    std::cout << "\nnext edge at each junction of the true routes\n"
              << std::left << std::setw(20) << "method" << std::right << std::setw(10) << "accuracy"
              << std::setw(10) << "choices\n";
    for (const auto& n : r.next_edges)
        std::cout << std::left << std::setw(20) << n.method << std::right << std::setprecision(3)
                  << std::setw(10) << n.accuracy << std::setw(9) << n.choices << "\n";
    return 0;
}

}  // namespace

void add_predict_commands(CLI::App& app, Runner& run) {
    auto ds = std::make_shared<DestinationArgs>();
    auto* dst =
        app.add_subcommand("destination", "Where is this trip going? Posterior over destinations");
    dst->add_option("--model", ds->model, "trained model")->required();
    dst->add_option("--edges", ds->edges, "the trip so far: comma-separated edge ids")
        ->delimiter(',');
    dst->add_option("--trace", ds->trace, "or a file of LON,LAT lines, map-matched")
        ->check(CLI::ExistingFile);
    dst->add_option("-k", ds->k, "destinations and areas to list")
        ->check(CLI::PositiveNumber)
        ->capture_default_str();
    dst->add_option("--cell", ds->cell_m, "area size (m)")
        ->check(CLI::PositiveNumber)
        ->capture_default_str();
    dst->add_option("--format", ds->format, "json or geojson")
        ->check(CLI::IsMember({"json", "geojson"}))
        ->capture_default_str();
    dst->add_option("--net", ds->net, "network (default: the model's)")->check(CLI::ExistingFile);
    add_db_option(dst, ds->db);
    on_parsed(dst, run, ds, destination);

    auto ev = std::make_shared<EvalArgs>();
    auto* evc =
        app.add_subcommand("eval", "Held-out route and destination metrics against baselines");
    evc->add_option("--model", ev->model, "trained model");
    evc->add_option("--learners", ev->learners,
                    "or: train these learners (comma-separated, docs/learners.md) on the train "
                    "split and compare their routes; needs --net")
        ->delimiter(',')
        ->check(CLI::IsMember(baselines::learner_names()));
    evc->add_option("--features", ev->features, "--learners: comma-separated feature names")
        ->delimiter(',');
    evc->add_option("--threads", ev->threads, "--learners: threads (0: all cores)")
        ->capture_default_str();
    evc->add_option("--vclass", ev->vclass, "--learners: vehicle class of the network")
        ->capture_default_str();
    evc->add_option("--trips", ev->split, "split to evaluate on")
        ->check(CLI::IsMember({"train", "validation", "test"}))
        ->capture_default_str();
    add_report_options(evc, ev->report);
    evc->add_option("--net", ev->net, "network (default: the model's; needed with --learners)")
        ->check(CLI::ExistingFile);
    add_db_option(evc, ev->db);
    on_parsed(evc, run, ev, eval);
}

}  // namespace routepref::tools
