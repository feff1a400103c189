#include "tools/common.hpp"

#include <sys/resource.h>

#include <charconv>
#include <chrono>
#include <fstream>
#include <iostream>
#include <stdexcept>

#include "graph/features.hpp"
#include "graph/fingerprint.hpp"
#include "graph/shortest_path.hpp"
#include "importers/network.hpp"
#include "maxent/move_cost.hpp"
#include "store/database.hpp"

namespace routepref::tools {

using nlohmann::json;

double peak_rss_mb() {
    rusage ru{};
    getrusage(RUSAGE_SELF, &ru);
    return static_cast<double>(ru.ru_maxrss) / 1024.0;
}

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
        std::cerr << "; " << diag.warning_count()
                  << " warnings, first: " << diag.messages().front();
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

json route_json(const graph::RoadGraph& g, const std::vector<graph::EdgeIndex>& edges, json extra) {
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
    return {{"type", "Feature"},
            {"geometry", {{"type", "LineString"}, {"coordinates", coords}}},
            {"properties", properties}};
}

json geojson_collection(std::vector<json> features) {
    return {{"type", "FeatureCollection"}, {"features", std::move(features)}};
}

Profile read_profile(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw std::runtime_error(path + ": cannot open profile");
    json j;
    try {
        j = json::parse(in);
    } catch (const json::parse_error& e) {
        throw std::runtime_error(path + ": not valid JSON: " + e.what());
    }
    if (!j.is_object() || !j.contains("weights") || !j["weights"].is_object())
        throw std::runtime_error(
            path + ": a profile needs {\"name\": ..., \"weights\": {feature: weight}}");
    Profile p;
    p.name = j.value("name", std::string("profile"));
    for (const auto& [feature, w] : j["weights"].items()) {
        graph::feature_kind(feature);  // throws on unknown names
        if (!w.is_number() || w.get<double>() < 0)
            throw std::runtime_error(path + ": weight of '" + feature + "' must be a number >= 0");
        p.features.push_back(feature);
        p.weights.push_back(w.get<double>());
    }
    if (p.features.empty()) throw std::runtime_error(path + ": the profile has no weights");
    return p;
}

std::vector<std::uint32_t> edge_indices(const graph::RoadGraph& g,
                                        const std::vector<std::string>& ids) {
    std::vector<std::uint32_t> out;
    out.reserve(ids.size());
    for (const auto& id : ids) {
        const auto e = g.find_edge(id);
        if (!e)
            throw std::runtime_error("stored trip uses edge '" + id + "', which the network lacks");
        out.push_back(e->value());
    }
    return out;
}

std::string model_network_path(const std::string& db, const std::string& name) {
    const auto m = store::Database(db).model(name);
    if (!m) throw std::runtime_error("no model '" + name + "' in " + db);
    return m->network_path;
}

UsableModel load_model(const std::string& db, const std::string& name, const graph::RoadGraph& g,
                       const std::string& net_path) {
    store::Database database(db);
    const auto m = database.model(name);
    if (!m) throw std::runtime_error("no model '" + name + "' in " + db);
    const std::string fp = graph::fingerprint(g);
    if (m->network_fingerprint != fp)
        throw std::runtime_error("model '" + name + "' was trained on network " +
                                 m->network_fingerprint + " (" + m->network_path + "), not on " +
                                 net_path + " (" + fp + "); train it on this network first");
    const json metrics = json::parse(m->metrics_json.empty() ? "{}" : m->metrics_json);
    return {m->features,
            Eigen::Map<const Eigen::VectorXd>(m->weights.data(),
                                              static_cast<Eigen::Index>(m->weights.size())),
            metrics.value("move_cost", 0.0)};
}

graph::FeatureMatrices UsableModel::features_on(const graph::RoadGraph& g) const {
    return maxent::model_features(g, features, move_cost);
}

}  // namespace routepref::tools
