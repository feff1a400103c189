#pragma once
// A stored model opened on its network, the one way every command that answers questions
// with a model starts: the store opened once, the network loaded for the vehicle class the
// model was trained for, its fingerprint checked against the model's, the learned costs and
// the route model built.
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "graph/features.hpp"
#include "maxent/likelihood.hpp"
#include "pipeline/network.hpp"
#include "predict/destination.hpp"
#include "predict/route_model.hpp"
#include "store/database.hpp"

namespace routepref::pipeline {

// The route costs of a stored model on its network, whichever learner made it.
graph::RouteCosts model_costs(const graph::RoadGraph& graph, const store::ModelRow& row);

struct OpenModel {
    // `net`: the network file to use; empty: the one the model was trained on. Throws when
    // the model is missing or was trained on another network (or vehicle class).
    OpenModel(const std::string& db_path, const std::string& name, const std::string& net = "");
    OpenModel(const OpenModel&) = delete;  // the route model refers to `network`
    OpenModel& operator=(const OpenModel&) = delete;

    store::Database db;
    store::ModelRow row;
    Network network;
    Eigen::VectorXd theta;  // ordered as row.features
    double move_cost = 0;   // charged on every move (maxent/move_cost.hpp); 0 in older models

    // The model's route costs; a learner without them (OptV: baselines::has_route_costs) has
    // none, and routes() throws saying so (it routes with baselines::own_router).
    bool has_routes() const { return m_routes.has_value(); }
    const predict::RouteModel& routes() const;
    // The path sums of the model's route distribution (destination questions); throws naming
    // the learner when it has none (baselines::route_probability).
    const maxent::PathSums& path_sums() const;

    // The learned edge costs without the move cost every move pays (maxent/move_cost.hpp):
    // what the drivers prefer and avoid, as the cost map and the map page colour it.
    Eigen::VectorXd preference_edge_cost() const {
        return routes().edge_cost().array() - move_cost;
    }
    // The network's stored trips of one split ("" for all), whole.
    std::vector<maxent::Trip> trips(const std::string& split) const;
    // The destinations of the train split, smoothed: the prior of destination questions.
    predict::DestinationPrior prior() const;

  private:
    std::optional<predict::RouteModel> m_routes;
};

}  // namespace routepref::pipeline
