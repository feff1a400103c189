#pragma once
// A stored model evaluated on one split of its network's trips: its most likely routes against
// the shortest-time and shortest-distance routes, its destination posterior against the prior
// alone and against "the trip ends where it is now", and its next edge at each junction of the
// true routes against the fastest continuation (predict/evaluation.hpp defines the metrics).
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "pipeline/model.hpp"
#include "pipeline/network.hpp"
#include "pipeline/steps.hpp"
#include "predict/evaluation.hpp"

namespace routepref::pipeline {

struct EvaluationReport {
    std::string model, split;
    std::size_t trips = 0;
    std::vector<predict::RouteMetrics> routes;  // model, shortest_time, shortest_distance
    std::vector<predict::DestinationMetrics> destinations;  // after 20, 40, 60, 80 %
    std::vector<predict::NextEdgeMetrics> next_edges;       // model, fastest
    std::string not_evaluated;  // what was left out, and why (a learner without path sums)
    nlohmann::json to_json() const;
};
// Throws when the split holds no trips of the model's network.
EvaluationReport evaluate_model(const OpenModel& model, const std::string& split);

// The most likely routes of a model (whichever learner made it, stored or not) against the
// true ones, with its NLL per trip where its learner defines a route distribution.
// `routes`: the model's route costs, or null for a learner that routes on its own (OptV).
predict::RouteMetrics model_route_metrics(const graph::RoadGraph& graph, const store::ModelRow& row,
                                          const predict::RouteModel* routes,
                                          const std::vector<maxent::Trip>& test,
                                          const std::string& method);

// The learners side by side (`eval --learners`): each trained on the network's train split
// with the same settings (nothing is stored), their routes on `split` next to shortest time
// and shortest distance.
struct LearnerRow {
    std::string learner;
    predict::RouteMetrics routes;
    double train_seconds = 0;  // the whole of train_into: MaxEnt's λ grid and standard errors too
    nlohmann::json report;     // what the learner reported (pipeline::TrainReport::learner_report)
};
struct ComparisonReport {
    std::string split;
    std::size_t train_trips = 0, trips = 0;
    std::vector<LearnerRow> learners;
    std::vector<predict::RouteMetrics> baselines;  // shortest_time, shortest_distance
    nlohmann::json to_json() const;
};
ComparisonReport compare_learners(store::Database& db, const Network& net,
                                  const std::vector<std::string>& learners,
                                  const TrainSettings& settings, const std::string& split);

}  // namespace routepref::pipeline
