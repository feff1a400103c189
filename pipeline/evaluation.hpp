#pragma once
// A stored model evaluated on one split of its network's trips: its most likely routes against
// the shortest-time and shortest-distance routes, its destination posterior against the prior
// alone and against "the trip ends where it is now", and its next edge at each junction of the
// true routes against the fastest continuation (predict/evaluation.hpp defines the metrics).
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "pipeline/model.hpp"
#include "predict/evaluation.hpp"

namespace routepref::pipeline {

struct EvaluationReport {
    std::string model, split;
    std::size_t trips = 0;
    std::vector<predict::RouteMetrics> routes;  // model, shortest_time, shortest_distance
    std::vector<predict::DestinationMetrics> destinations;  // after 20, 40, 60, 80 %
    std::vector<predict::NextEdgeMetrics> next_edges;       // model, fastest
    nlohmann::json to_json() const;
};
// Throws when the split holds no trips of the model's network.
EvaluationReport evaluate_model(const OpenModel& model, const std::string& split);

}  // namespace routepref::pipeline
