#pragma once
// Helpers shared by the sub-commands: loading a network with progress, endpoints, JSON.
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "graph/features.hpp"
#include "graph/road_graph.hpp"

namespace routepref::tools {

// Peak resident memory of this process so far (MB).
double peak_rss_mb();

// Loads a network, reporting time and warnings on stderr. Throws on bad input.
graph::RoadGraph load_graph(const std::string& path, const std::string& vclass);

struct Endpoint {
    graph::EdgeIndex edge;
    double snap_m = 0;  // distance from the given point to the edge (0 for an edge id)
};
// "EDGE_ID" or "LON,LAT" (snapped to the nearest edge). Throws std::runtime_error.
Endpoint resolve_endpoint(const graph::RoadGraph& g, const std::string& text,
                          const std::string& option);

// {"edges": [...], "length_m", "travel_time_s"} plus `extra`.
nlohmann::json route_json(const graph::RoadGraph& g, const std::vector<graph::EdgeIndex>& edges,
                          nlohmann::json extra);
// A GeoJSON LineString feature of the route with `properties`.
nlohmann::json route_feature(const graph::RoadGraph& g, const std::vector<graph::EdgeIndex>& edges,
                             const nlohmann::json& properties);
nlohmann::json geojson_collection(std::vector<nlohmann::json> features);

// A profile file: {"name": "...", "weights": {"travel_time": 1.0, ...}}. Throws naming the
// file on unknown features or negative weights.
struct Profile {
    std::string name;
    std::vector<std::string> features;
    std::vector<double> weights;
};
Profile read_profile(const std::string& path);

// Edge ids of stored trips -> edge indices of `g`. Throws if an id is missing.
std::vector<std::uint32_t> edge_indices(const graph::RoadGraph& g,
                                        const std::vector<std::string>& ids);

// A stored model's weights for use on `g`; refuses a model trained on another network.
struct UsableModel {
    std::vector<std::string> features;
    Eigen::VectorXd theta;
    double move_cost = 0;  // charged on every move (maxent/move_cost.hpp); 0 in older models
    // The model's features on `g`, its move cost included.
    graph::FeatureMatrices features_on(const graph::RoadGraph& g) const;
};
// The network a stored model was trained on (its path as given at training time).
std::string model_network_path(const std::string& db, const std::string& name);
UsableModel load_model(const std::string& db, const std::string& name, const graph::RoadGraph& g,
                       const std::string& net_path);

}  // namespace routepref::tools
