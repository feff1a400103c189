#pragma once
// The answers to route and destination questions as JSON, one shape whoever asks: the command
// line (`route`, `destination`) and the HTTP server (`serve`) print the same objects.
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "graph/geometry.hpp"
#include "graph/road_graph.hpp"
#include "matching/map_matcher.hpp"
#include "predict/destination.hpp"
#include "predict/route_model.hpp"

namespace routepref::pipeline {

// A query's end on the network: the edge and how far the given point lay from it (0 for an
// edge id).
struct Endpoint {
    graph::EdgeIndex edge;
    double snap_m = 0;
};

// {"edges": [...], "street_names", "length_m", "travel_time_s"} plus `extra`.
nlohmann::json route_json(const graph::RoadGraph& g, const std::vector<graph::EdgeIndex>& edges,
                          nlohmann::json extra);
// A GeoJSON LineString feature of the route with `properties`.
nlohmann::json route_feature(const graph::RoadGraph& g, const std::vector<graph::EdgeIndex>& edges,
                             const nlohmann::json& properties);
nlohmann::json geojson_collection(std::vector<nlohmann::json> features);

// {"from", "to" (edge, snap_m), "routes" (rank, cost, cost_type, probability where learned,
// and route_json), "geojson"}: the most likely route and up to k - 1 alternatives from the
// model's route distribution when `learned`, else the one cheapest route. None when there is
// no route.
std::optional<nlohmann::json> route_answer(const graph::RoadGraph& g,
                                           const predict::RouteModel& model, Endpoint from,
                                           Endpoint to, int k, bool learned,
                                           const std::string& cost_type);
// The same for routes found already (`learned`: with their probabilities), most likely first.
std::optional<nlohmann::json> route_answer(const graph::RoadGraph& g,
                                           const std::vector<predict::ScoredRoute>& routes,
                                           Endpoint from, Endpoint to, bool learned,
                                           const std::string& cost_type);

// {"observed" (edge ids), "top" (edge, probability, lon, lat), "areas" (lon, lat, probability),
// "geojson"}: the k most probable destinations and areas of `cell_m` metres.
nlohmann::json destination_answer(const graph::RoadGraph& g,
                                  const predict::DestinationPredictor& predictor,
                                  const std::vector<graph::EdgeIndex>& observed, int k,
                                  double cell_m);

// The trip so far from its fixes: the matched path (the spans' edges in order; fixes beyond
// the map or near no road left out). A single fix is snapped to its nearest candidate. Throws
// std::invalid_argument when no fix matches a road.
std::vector<graph::EdgeIndex> observed_from_fixes(const matching::MapMatcher& matcher,
                                                  std::span<const graph::GpsPoint> fixes);

}  // namespace routepref::pipeline
