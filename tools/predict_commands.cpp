// Sub-commands that answer questions with a trained model: destination and eval.
#include <charconv>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>

#include "graph/features.hpp"
#include "graph/fingerprint.hpp"
#include "graph/shortest_path.hpp"
#include "predict/evaluation.hpp"
#include "store/database.hpp"
#include "tools/commands.hpp"
#include "tools/common.hpp"
#include "tools/pipeline.hpp"

namespace routepref::tools {

using graph::EdgeIndex;
using nlohmann::json;

namespace {

// The prior over destinations: the train split's destinations, smoothed.
std::vector<EdgeIndex> observed_edges(const graph::RoadGraph& g, const DestinationOptions& o) {
    std::vector<EdgeIndex> edges;
    if (!o.edges.empty()) {
        for (const auto& id : o.edges) {
            const auto e = g.find_edge(id);
            if (!e) throw std::runtime_error("--edges: unknown edge '" + id + "'");
            edges.push_back(*e);
        }
        return edges;
    }
    std::ifstream in(o.trace);
    if (!in) throw std::runtime_error(o.trace + ": cannot open trace");
    std::vector<std::string> points;
    std::string line;
    for (std::size_t n = 1; std::getline(in, line); ++n) {
        line = line.substr(0, line.find('#'));
        if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
        if (line.find(',') == std::string::npos)
            throw std::runtime_error(o.trace + ":" + std::to_string(n) + ": expected LON,LAT");
        points.push_back(line);
    }
    if (points.empty()) throw std::runtime_error(o.trace + ": no points");
    // Only the first and the last position enter the posterior (A and B of the formula).
    edges.push_back(resolve_endpoint(g, points.front(), o.trace + " first point").edge);
    if (points.size() > 1)
        edges.push_back(resolve_endpoint(g, points.back(), o.trace + " last point").edge);
    return edges;
}

json point_feature(double lon, double lat, json properties) {
    return {{"type", "Feature"},
            {"geometry", {{"type", "Point"}, {"coordinates", {lon, lat}}}},
            {"properties", std::move(properties)}};
}

}  // namespace

int destination(const DestinationOptions& o) {
    if (o.edges.empty() == o.trace.empty())
        throw std::runtime_error("give the trip so far with exactly one of --edges and --trace");
    const std::string net = o.net.empty() ? model_network_path(o.db, o.model) : o.net;
    const graph::RoadGraph g = load_graph(net, "passenger");
    const UsableModel m = load_model(o.db, o.model, g, net);
    const predict::RouteModel model(g, m.features_on(g), m.theta);
    predict::DestinationPredictor predictor(g, model.path_sums(),
                                            prior_from_log(store::Database(o.db), g));
    const auto observed = observed_edges(g, o);
    const auto p = predictor.posterior(observed);
    json top = json::array(), features = json::array();
    for (const auto& [e, prob] : predict::DestinationPredictor::top_k(p, o.k)) {
        json item = {{"edge", g.edge_id(e)}, {"probability", prob}};
        const auto mid = predictor.midpoint_xy(e);
        double lon = mid.x, lat = mid.y;
        if (g.geo_referenced()) {
            const auto ll = g.shape_lonlat(e);
            lon = ll[ll.size() / 2].lon, lat = ll[ll.size() / 2].lat;
        }
        item["lon"] = lon, item["lat"] = lat;
        features.push_back(point_feature(
            lon, lat, {{"kind", "edge"}, {"edge", g.edge_id(e)}, {"probability", prob}}));
        top.push_back(item);
    }
    json areas = json::array();
    const auto all_areas = predictor.areas(p, o.cell_m);
    for (std::size_t i = 0; i < all_areas.size() && i < static_cast<std::size_t>(o.k); ++i) {
        const auto& a = all_areas[i];
        areas.push_back({{"lon", a.lon}, {"lat", a.lat}, {"probability", a.probability}});
        features.push_back(point_feature(
            a.lon, a.lat,
            {{"kind", "area"}, {"probability", a.probability}, {"cell_m", o.cell_m}}));
    }
    const json collection = geojson_collection(features);
    if (o.format == "geojson") {
        std::cout << collection.dump(2) << "\n";
        return 0;
    }
    json seen = json::array();
    for (auto e : observed) seen.push_back(g.edge_id(e));
    std::cout
        << json{{"observed", seen}, {"top", top}, {"areas", areas}, {"geojson", collection}}.dump(2)
        << "\n";
    return 0;
}

int eval(const EvalOptions& o) {
    const std::string net = o.net.empty() ? model_network_path(o.db, o.model) : o.net;
    const graph::RoadGraph g = load_graph(net, "passenger");
    const UsableModel m = load_model(o.db, o.model, g, net);
    std::vector<maxent::Trip> test;
    for (const auto& row : store::Database(o.db).trips(graph::fingerprint(g), o.trips))
        test.push_back({edge_indices(g, row.edges)});
    if (test.empty())
        throw std::runtime_error("no '" + o.trips + "' trips for this network in " + o.db);
    std::cerr << "evaluating '" << o.model << "' on " << test.size() << " " << o.trips
              << " trips ...\n";

    const predict::RouteModel model(g, m.features_on(g), m.theta);
    const predict::RouteModel fastest(g, graph::compute_features(g, {"travel_time"}),
                                      Eigen::VectorXd::Ones(1));
    const predict::RouteModel shortest(g, graph::compute_features(g, {"length"}),
                                       Eigen::VectorXd::Ones(1));
    const std::vector<predict::RouteMetrics> routes = {
        predict::evaluate_routes(g, "model", predict::most_likely_routes(model), test, &model),
        predict::evaluate_routes(g, "shortest_time", predict::most_likely_routes(fastest), test),
        predict::evaluate_routes(g, "shortest_distance", predict::most_likely_routes(shortest),
                                 test)};
    const auto prior = prior_from_log(store::Database(o.db), g);
    predict::DestinationPredictor predictor(g, model.path_sums(), prior);
    const auto dests =
        predict::evaluate_destinations(g, predictor, prior, test, {0.2, 0.4, 0.6, 0.8});

    json out = {{"model", o.model},
                {"trips", o.trips},
                {"n", test.size()},
                {"routes", json::array()},
                {"destinations", json::array()}};
    for (const auto& r : routes)
        out["routes"].push_back(
            {{"method", r.method},
             {"distance_match", r.distance_match},
             {"share_90", r.share_90},
             {"exact", r.exact},
             {"nll_per_trip", r.nll_per_trip ? json(*r.nll_per_trip) : json(nullptr)},
             {"trips", r.trips}});
    for (const auto& d : dests)
        out["destinations"].push_back({{"method", d.method},
                                       {"fraction", d.fraction},
                                       {"top1", d.top1},
                                       {"top5", d.top5},
                                       {"mean_error_m", d.mean_error_m},
                                       {"trips", d.trips}});
    if (!o.out.empty()) {
        std::ofstream file(o.out);
        file << out.dump(2) << "\n";
        if (!file) throw std::runtime_error(o.out + ": cannot write the result");
    }
    if (o.json) {
        std::cout << out.dump(2) << "\n";
        return 0;
    }
    std::cout << "routes (" << test.size() << " " << o.trips << " trips)\n"
              << std::left << std::setw(20) << "method" << std::right << std::setw(10)
              << "dist.match" << std::setw(10) << ">=90%" << std::setw(10) << "exact"
              << std::setw(12) << "NLL/trip\n";
    std::cout << std::fixed;
    for (const auto& r : routes) {
        std::cout << std::left << std::setw(20) << r.method << std::right << std::setprecision(3)
                  << std::setw(10) << r.distance_match << std::setw(10) << r.share_90
                  << std::setw(10) << r.exact << std::setw(11);
        if (r.nll_per_trip)
            std::cout << *r.nll_per_trip;
        else
            std::cout << "-";
        std::cout << "\n";
    }
    std::cout << "\ndestinations\n"
              << std::left << std::setw(10) << "observed" << std::setw(10) << "method" << std::right
              << std::setw(8) << "top-1" << std::setw(8) << "top-5" << std::setw(14) << "error (m)"
              << "\n";
    for (const auto& d : dests)
        std::cout << std::left << std::setw(10)
                  << (std::to_string(static_cast<int>(d.fraction * 100)) + " %") << std::setw(10)
                  << d.method << std::right << std::setprecision(3) << std::setw(8) << d.top1
                  << std::setw(8) << d.top5 << std::setprecision(0) << std::setw(14)
                  << d.mean_error_m << "\n";
    return 0;
}

}  // namespace routepref::tools
