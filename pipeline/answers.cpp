#include "pipeline/answers.hpp"

#include <stdexcept>

namespace routepref::pipeline {

using graph::EdgeIndex;
using nlohmann::json;

json route_json(const graph::RoadGraph& g, const std::vector<EdgeIndex>& edges, json extra) {
    json ids = json::array(), names = json::array();
    double length = 0, time = 0;
    for (auto e : edges) {
        ids.push_back(g.edge_id(e));
        if (!g.name(e).empty() && (names.empty() || names.back() != g.name(e)))
            names.push_back(g.name(e));
        length += g.length_m(e);
        time += g.travel_time_s(e);
    }
    json out = std::move(extra);
    out["edges"] = ids;
    out["street_names"] = names;
    out["length_m"] = length;
    out["travel_time_s"] = time;
    return out;
}

json route_feature(const graph::RoadGraph& g, const std::vector<EdgeIndex>& edges,
                   const json& properties) {
    json coords = json::array();
    for (auto e : edges) {
        if (g.geo_referenced()) {
            for (auto p : g.shape_lonlat(e)) coords.push_back({p.lon, p.lat});
        } else {
            for (auto p : g.shape_xy(e)) coords.push_back({p.x, p.y});
        }
    }
    return {{"type", "Feature"},
            {"geometry", {{"type", "LineString"}, {"coordinates", coords}}},
            {"properties", properties}};
}

json geojson_collection(std::vector<json> features) {
    return {{"type", "FeatureCollection"}, {"features", std::move(features)}};
}

std::optional<json> route_answer(const graph::RoadGraph& g, const predict::RouteModel& model,
                                 Endpoint from, Endpoint to, int k, bool learned,
                                 const std::string& cost_type) {
    std::vector<predict::ScoredRoute> routes;
    if (learned)
        routes = model.alternatives(from.edge, to.edge, k);
    else if (auto p = model.most_likely(from.edge, to.edge))
        routes.push_back({p->edges, p->cost, 0});
    return route_answer(g, routes, from, to, learned, cost_type);
}

std::optional<json> route_answer(const graph::RoadGraph& g,
                                 const std::vector<predict::ScoredRoute>& routes, Endpoint from,
                                 Endpoint to, bool learned, const std::string& cost_type) {
    if (routes.empty()) return std::nullopt;
    json list = json::array(), features = json::array();
    for (std::size_t i = 0; i < routes.size(); ++i) {
        json props = {{"rank", i + 1}, {"cost", routes[i].cost}, {"cost_type", cost_type}};
        if (learned) props["probability"] = routes[i].probability;
        const json r = route_json(g, routes[i].edges, props);
        features.push_back(route_feature(g, routes[i].edges, r));
        list.push_back(r);
    }
    return json{{"from", {{"edge", g.edge_id(from.edge)}, {"snap_m", from.snap_m}}},
                {"to", {{"edge", g.edge_id(to.edge)}, {"snap_m", to.snap_m}}},
                {"routes", list},
                {"geojson", geojson_collection(std::move(features))}};
}

namespace {
json point_feature(double lon, double lat, json properties) {
    return {{"type", "Feature"},
            {"geometry", {{"type", "Point"}, {"coordinates", {lon, lat}}}},
            {"properties", std::move(properties)}};
}
}  // namespace

json destination_answer(const graph::RoadGraph& g, const predict::DestinationPredictor& predictor,
                        const std::vector<EdgeIndex>& observed, int k, double cell_m) {
    const auto p = predictor.posterior(observed);
    json top = json::array(), features = json::array();
    for (const auto& [e, prob] : predict::DestinationPredictor::top_k(p, k)) {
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
    const auto all_areas = predictor.areas(p, cell_m);
    for (std::size_t i = 0; i < all_areas.size() && i < static_cast<std::size_t>(k); ++i) {
        const auto& a = all_areas[i];
        areas.push_back({{"lon", a.lon}, {"lat", a.lat}, {"probability", a.probability}});
        features.push_back(point_feature(
            a.lon, a.lat, {{"kind", "area"}, {"probability", a.probability}, {"cell_m", cell_m}}));
    }
    json seen = json::array();
    for (auto e : observed) seen.push_back(g.edge_id(e));
    return {{"observed", seen},
            {"top", top},
            {"areas", areas},
            {"geojson", geojson_collection(std::move(features))}};
}

std::vector<EdgeIndex> observed_from_fixes(const matching::MapMatcher& matcher,
                                           std::span<const graph::GpsPoint> fixes) {
    std::vector<EdgeIndex> edges;
    if (fixes.size() == 1) {
        const auto& index = matcher.index();
        const auto xy = index.to_local(fixes[0].position());
        if (index.inside_area(xy))
            if (const auto c = index.near(xy, 200, 1); !c.empty()) edges.push_back(c[0].edge);
    } else {
        for (const auto& span : matcher.match(fixes).spans)
            for (auto e : span.edges)
                if (edges.empty() || edges.back() != e) edges.push_back(e);
    }
    if (edges.empty())
        throw std::invalid_argument("no fix of the trip lies near a road of the map");
    return edges;
}

}  // namespace routepref::pipeline
