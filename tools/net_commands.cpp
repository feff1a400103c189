// routepref net-info: what a network holds. routepref route: fastest, shortest or most likely
// routes between two edges or points.
#include <cmath>
#include <iomanip>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>

#include "baselines/learner.hpp"
#include "graph/features.hpp"
#include "graph/shortest_path.hpp"
#include "importers/graph_file.hpp"
#include "maxent/move_cost.hpp"
#include "pipeline/model.hpp"
#include "pipeline/network.hpp"
#include "predict/route_model.hpp"
#include "tools/cli.hpp"

namespace routepref::tools {

using graph::EdgeIndex;
using nlohmann::json;

namespace {

struct NetInfoArgs {
    NetworkArgs network;
    std::vector<std::string> exclude_classes;  // road classes left out (e.g. service)
    bool json = false;
    std::string save;  // where to save the graph described (.rpgraph)
};

int net_info(const NetInfoArgs& o) {
    graph::RoadGraph g = pipeline::load_network(o.network.net, o.network.vclass).graph;
    if (!o.exclude_classes.empty()) {
        std::vector<bool> keep(g.num_edges(), true);
        for (const auto& name : o.exclude_classes) {
            bool known = false;
            const auto cls = graph::road_class_from_type(name, &known);
            if (!known && name != "other")
                throw std::runtime_error("--exclude-class: unknown road class '" + name + "'");
            for (std::size_t e = 0; e < g.num_edges(); ++e)
                if (g.road_class(EdgeIndex(e)) == cls) keep[e] = false;
        }
        g = graph::induced_subgraph(g, keep);
    }
    if (!o.save.empty()) {
        if (!o.save.ends_with(".rpgraph"))
            throw std::runtime_error("--save " + o.save +
                                     ": name it NAME.rpgraph, so that --net reads it back");
        importers::write_graph_file(g, o.network.vclass, o.save);
        std::cerr << "saved the graph to " << o.save << "\n";
    }
    double total = 0;
    double min_lon = std::numeric_limits<double>::infinity(), max_lon = -min_lon;
    double min_lat = min_lon, max_lat = -min_lon;
    for (std::size_t e = 0; e < g.num_edges(); ++e) {
        total += g.length_m(EdgeIndex(e));
        for (auto p : g.shape_lonlat(EdgeIndex(e))) {
            min_lon = std::min(min_lon, p.lon), max_lon = std::max(max_lon, p.lon);
            min_lat = std::min(min_lat, p.lat), max_lat = std::max(max_lat, p.lat);
        }
    }
    const auto components = graph::strong_components(g);
    const auto names = graph::all_feature_names();
    const auto f = graph::compute_features(g, names);

    json out;
    out["net"] = o.network.net;
    out["vclass"] = o.network.vclass;
    out["excluded_classes"] = o.exclude_classes;
    out["edges"] = g.num_edges();
    out["transitions"] = g.num_transitions();
    out["junctions"] = g.num_junctions();
    out["total_length_m"] = total;
    out["geo_referenced"] = g.geo_referenced();
    if (g.geo_referenced())
        out["bbox"] = {
            {"min_lon", min_lon}, {"min_lat", min_lat}, {"max_lon", max_lon}, {"max_lat", max_lat}};
    json classes = json::object();
    for (std::size_t e = 0; e < g.num_edges(); ++e) {
        auto& c = classes[std::string(graph::to_string(g.road_class(EdgeIndex(e))))];
        if (c.is_null()) c = {{"edges", 0}, {"length_m", 0.0}};
        c["edges"] = c["edges"].get<std::size_t>() + 1;
        c["length_m"] = c["length_m"].get<double>() + g.length_m(EdgeIndex(e));
    }
    out["road_classes"] = classes;
    out["strongly_connected_components"] = {{"count", components.count},
                                            {"largest_edges", components.largest_size}};
    json features = json::object();
    auto summarise = [&](const graph::FeatureMatrix& m, const std::vector<int>& cols) {
        for (std::size_t c = 0; c < cols.size(); ++c) {
            const auto col = m.col(static_cast<Eigen::Index>(c));
            features[names[cols[c]]] = {{"min", col.size() ? col.minCoeff() : 0.0},
                                        {"mean", col.size() ? col.mean() : 0.0},
                                        {"max", col.size() ? col.maxCoeff() : 0.0}};
        }
    };
    summarise(f.edge, f.edge_columns);
    summarise(f.transition, f.transition_columns);
    out["features"] = features;

    if (o.json) {
        std::cout << out.dump(2) << "\n";
        return 0;
    }
    std::cout << std::fixed << std::setprecision(1);
    std::cout << "network        " << o.network.net << "\n"
              << "edges          " << g.num_edges() << " (vClass " << o.network.vclass << ")\n"
              << "transitions    " << g.num_transitions() << "\n"
              << "junctions      " << g.num_junctions() << "\n"
              << "total length   " << total / 1000 << " km\n";
    if (g.geo_referenced())
        std::cout << std::setprecision(5) << "bounding box   lon " << min_lon << " .. " << max_lon
                  << ", lat " << min_lat << " .. " << max_lat << "\n";
    std::cout << "components     " << components.count << " strongly connected, largest "
              << components.largest_size << " edges\n";
    std::cout << "features       (min / mean / max)\n" << std::setprecision(3);
    for (const auto& [name, s] : features.items())
        std::cout << "  " << std::left << std::setw(20) << name << std::right << std::setw(10)
                  << s["min"].get<double>() << std::setw(10) << s["mean"].get<double>()
                  << std::setw(10) << s["max"].get<double>() << "\n";
    return 0;
}

struct RouteArgs {
    NetworkArgs network;
    std::string cost = "time";  // time | length (ignored with a model)
    std::string model;          // a trained model: route by its learned costs
    std::string db = "routepref.db";
    std::string from, to;         // EDGE or LON,LAT
    std::string format = "json";  // json | geojson
    int k = 1;                    // routes to return (with a model)
};

// Prints a route answer, or says there is no route (exit code 1).
int print_answer(const graph::RoadGraph& g, const RouteArgs& o, Endpoint from, Endpoint to,
                 const std::optional<nlohmann::json>& answer) {
    if (!answer) {
        std::cerr << "routepref route: no route from '" << g.edge_id(from.edge) << "' to '"
                  << g.edge_id(to.edge) << "'\n";
        return 1;
    }
    std::cout << (o.format == "geojson" ? (*answer)["geojson"] : *answer).dump(2) << "\n";
    return 0;
}

// `learned`: the model's route distribution gives the routes their probabilities.
int print_routes(const graph::RoadGraph& g, const RouteArgs& o, const predict::RouteModel& model,
                 bool learned) {
    const Endpoint from = resolve_endpoint(g, o.from, "--from");
    const Endpoint to = resolve_endpoint(g, o.to, "--to");
    return print_answer(g, o, from, to,
                        pipeline::route_answer(g, model, from, to, o.k, learned,
                                               o.model.empty() ? o.cost : "model:" + o.model));
}

// The most likely route of a learner that routes on its own (OptV: no cost per move).
int print_own_route(const pipeline::OpenModel& m, const RouteArgs& o) {
    if (o.k != 1)
        throw std::runtime_error("-k: alternatives come from a model's route distribution, and " +
                                 m.row.learner + "'s model has none");
    const auto& g = m.network.graph;
    const Endpoint from = resolve_endpoint(g, o.from, "--from");
    const Endpoint to = resolve_endpoint(g, o.to, "--to");
    const auto features = maxent::model_features(g, m.row.features, m.move_cost);
    const auto router = baselines::own_router(m.row.learner, g, features,
                                              nlohmann::json::parse(m.row.parameters_json));
    std::vector<predict::ScoredRoute> routes;
    if (const auto p = router(from.edge, to.edge)) routes.push_back({p->edges, p->cost, 0});
    return print_answer(g, o, from, to,
                        pipeline::route_answer(g, routes, from, to, false, "model:" + o.model));
}

int route(const RouteArgs& o) {
    if (!o.model.empty()) {
        // the model's own network and vehicle class unless --net names another file
        const pipeline::OpenModel m(o.db, o.model, o.network.net);
        if (!m.has_routes()) return print_own_route(m, o);
        // a learner without a distribution over routes has its least-cost route, no others
        const bool distribution =
            baselines::route_probability(m.row.learner) == baselines::RouteProbability::path_sums;
        if (!distribution && o.k != 1)
            throw std::runtime_error(
                "-k: alternatives come from a model's route distribution, "
                "and " +
                m.row.learner + "'s model has none");
        return print_routes(m.network.graph, o, m.routes(), distribution);
    }
    if (o.network.net.empty()) throw std::runtime_error("route needs --net (or --model)");
    if (o.k != 1)
        throw std::runtime_error(
            "-k needs --model: alternatives come from a model's route distribution");
    const auto net = pipeline::load_network(o.network.net, o.network.vclass);
    // One route engine for both: a one-feature model of time or length.
    const auto model =
        predict::one_feature_model(net.graph, o.cost == "time" ? "travel_time" : "length");
    return print_routes(net.graph, o, model, false);
}

}  // namespace

void add_net_commands(CLI::App& app, Runner& run) {
    auto info = std::make_shared<NetInfoArgs>();
    auto* ni = app.add_subcommand("net-info", "Counts, length, bounding box, components, features");
    add_network_options(ni, info->network, true);
    ni->add_option("--exclude-class", info->exclude_classes, "leave out a road class (repeatable)");
    ni->add_flag("--json", info->json, "machine-readable output");
    ni->add_option("--save", info->save,
                   "also save the graph described (after --exclude-class) as NAME.rpgraph, "
                   "which --net reads without parsing its source again");
    on_parsed(ni, run, info, net_info);

    auto ro = std::make_shared<RouteArgs>();
    auto* rt = app.add_subcommand(
        "route", "Fastest, shortest or most likely route(s) between two edges or points");
    add_network_options(rt, ro->network, false,
                        "network file (default with --model: the model's own)");
    rt->add_option("--cost", ro->cost, "what to minimise")
        ->check(CLI::IsMember({"time", "length"}))
        ->capture_default_str();
    rt->add_option("--from", ro->from, "origin: EDGE or LON,LAT")->required();
    rt->add_option("--to", ro->to, "destination: EDGE or LON,LAT")->required();
    rt->add_option("--format", ro->format, "json (route with GeoJSON inside) or geojson")
        ->check(CLI::IsMember({"json", "geojson"}))
        ->capture_default_str();
    rt->add_option("--model", ro->model, "route by a trained model's learned costs");
    rt->add_option("-k", ro->k, "number of distinct routes (with --model)")
        ->check(CLI::PositiveNumber)
        ->capture_default_str();
    add_db_option(rt, ro->db);
    on_parsed(rt, run, ro, route);
}

}  // namespace routepref::tools
