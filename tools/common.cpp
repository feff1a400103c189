#include "tools/common.hpp"

#include <charconv>
#include <chrono>
#include <iostream>
#include <stdexcept>

#include "graph/shortest_path.hpp"
#include "importers/network.hpp"

namespace routepref::tools {

using nlohmann::json;

graph::RoadGraph load_graph(const std::string& path, const std::string& vclass) {
    const auto start = std::chrono::steady_clock::now();
    importers::Diagnostics diag;
    std::cerr << "loading " << path << " ...\n";
    graph::RoadGraph g = importers::load_network(path, {vclass}, diag);
    const double s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::cerr << "loaded " << g.num_edges() << " edges, " << g.num_transitions()
              << " transitions in " << s << " s";
    if (diag.warning_count()) {
        std::cerr << "; " << diag.warning_count() << " warnings, first: " << diag.messages().front();
    }
    std::cerr << "\n";
    return g;
}

Endpoint resolve_endpoint(const graph::RoadGraph& g, const std::string& text,
                          const std::string& option) {
    if (auto e = g.find_edge(text)) return {*e, 0};
    const auto comma = text.find(',');
    if (comma != std::string::npos) {
        double lon = 0, lat = 0;
        auto [p1, e1] = std::from_chars(text.data(), text.data() + comma, lon);
        auto [p2, e2] = std::from_chars(text.data() + comma + 1, text.data() + text.size(), lat);
        if (e1 == std::errc() && e2 == std::errc() && p1 == text.data() + comma &&
            p2 == text.data() + text.size()) {
            auto snap = graph::nearest_edge(g, {lon, lat});
            if (!snap)
                throw std::runtime_error(option + " " + text +
                                         ": the network is not geo-referenced; give an edge id");
            std::cerr << option << " " << text << " snapped to edge '" << g.edge_id(snap->edge)
                      << "' at " << snap->distance_m << " m\n";
            return {snap->edge, snap->distance_m};
        }
    }
    throw std::runtime_error(option + " '" + text + "' is neither an edge id nor LON,LAT");
}

json route_json(const graph::RoadGraph& g, const std::vector<graph::EdgeIndex>& edges,
                json extra) {
    json ids = json::array();
    double length = 0, time = 0;
    for (auto e : edges) {
        ids.push_back(g.edge_id(e));
        length += g.length_m(e);
        time += g.travel_time_s(e);
    }
    json out = std::move(extra);
    out["edges"] = ids;
    out["length_m"] = length;
    out["travel_time_s"] = time;
    return out;
}

json route_feature(const graph::RoadGraph& g, const std::vector<graph::EdgeIndex>& edges,
                   const json& properties) {
    json coords = json::array();
    for (auto e : edges) {
        if (g.geo_referenced()) {
            for (auto p : g.shape_lonlat(e)) coords.push_back({p.lon, p.lat});
        } else {
            for (auto p : g.shape_xy(e)) coords.push_back({p.x, p.y});
        }
    }
    json props = properties;
    props.erase("geojson");
    return {{"type", "Feature"},
            {"geometry", {{"type", "LineString"}, {"coordinates", coords}}},
            {"properties", props}};
}

json geojson_collection(std::vector<json> features) {
    return {{"type", "FeatureCollection"}, {"features", std::move(features)}};
}

}  // namespace routepref::tools
