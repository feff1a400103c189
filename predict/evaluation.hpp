#pragma once
// Held-out evaluation of route and destination predictions.
//
// Routes, per method (a function from origin and destination edge to a route):
//   distance_match  share of the true route's length on edges the predicted route also uses
//   share_90        share of trips with distance_match >= 0.9
//   exact           share of trips predicted edge for edge
//   nll_per_trip    mean -log P(true route | o, d), for models only
// Destinations, after each observed fraction of a trip's length (the prefix always stops
// before the last edge): top-1 and top-5 hit rates and the mean distance in metres between
// the centroid of the predicted mass and the true destination's midpoint; for the baseline
// "here" (the trip ends where it is now: the midpoint of the last observed edge), the
// distance alone.
// Next edges, at each edge of a true route with more than one way on (a choice): the share of
// choices where a method's next edge is the one taken. "model": the most probable next edge
// heading for the trip's destination; "fastest": the next edge of the fastest route from there
// to the destination.
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "maxent/likelihood.hpp"
#include "predict/destination.hpp"
#include "predict/route_model.hpp"

namespace routepref::predict {

struct RouteMetrics {
    std::string method;
    double distance_match = 0;
    double share_90 = 0;
    double exact = 0;
    std::optional<double> nll_per_trip;
    std::size_t trips = 0;
};

struct DestinationMetrics {
    std::string method;
    double fraction = 0;
    std::optional<double> top1, top5;  // none for "here", which ranks no edges
    double mean_error_m = 0;
    std::size_t trips = 0;
};

struct NextEdgeMetrics {
    std::string method;
    double accuracy = 0;
    std::size_t choices = 0, trips = 0;
};

using RoutePredictor =
    std::function<std::optional<graph::Path>(graph::EdgeIndex, graph::EdgeIndex)>;

// A model's most likely route as a predictor (the model must outlive it).
RoutePredictor most_likely_routes(const RouteModel& model);

// Distance match of one predicted route against the true one.
double distance_match(const graph::RoadGraph& g, const std::vector<graph::EdgeIndex>& truth,
                      const std::vector<graph::EdgeIndex>& predicted);

RouteMetrics evaluate_routes(const graph::RoadGraph& g, const std::string& method,
                             const RoutePredictor& predict, const std::vector<maxent::Trip>& test,
                             const RouteModel* model_for_nll = nullptr);

// The prefix of a trip that covers `fraction` of its length, stopping before the last edge.
std::vector<graph::EdgeIndex> observed_prefix(const graph::RoadGraph& g, const maxent::Trip& trip,
                                              double fraction);

// Per fraction, in this order: "model" (the predictor's posterior), "prior" (the prior alone),
// "here".
std::vector<DestinationMetrics> evaluate_destinations(const graph::RoadGraph& g,
                                                      const DestinationPredictor& predictor,
                                                      const DestinationPrior& prior,
                                                      const std::vector<maxent::Trip>& test,
                                                      const std::vector<double>& fractions);

// "model" and "fastest", in this order.
std::vector<NextEdgeMetrics> evaluate_next_edges(const graph::RoadGraph& g, const RouteModel& model,
                                                 const RouteModel& fastest,
                                                 const std::vector<maxent::Trip>& test);

nlohmann::json to_json(const RouteMetrics& m);
nlohmann::json to_json(const DestinationMetrics& m);
nlohmann::json to_json(const NextEdgeMetrics& m);

}  // namespace routepref::predict
