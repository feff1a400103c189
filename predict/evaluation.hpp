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
// the centroid of the predicted mass and the true destination's midpoint.
#include <functional>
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
    double top1 = 0;
    double top5 = 0;
    double mean_error_m = 0;
    std::size_t trips = 0;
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

// method "model" uses the predictor's posterior, "prior" the prior alone.
std::vector<DestinationMetrics> evaluate_destinations(const graph::RoadGraph& g,
                                                      const DestinationPredictor& predictor,
                                                      const DestinationPrior& prior,
                                                      const std::vector<maxent::Trip>& test,
                                                      const std::vector<double>& fractions);

}  // namespace routepref::predict
