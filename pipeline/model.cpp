#include "pipeline/model.hpp"

#include <nlohmann/json.hpp>
#include <stdexcept>

#include "baselines/learner.hpp"
#include "maxent/move_cost.hpp"
#include "pipeline/trip_log.hpp"

namespace routepref::pipeline {

namespace {

store::ModelRow find_model(const store::Database& db, const std::string& db_path,
                           const std::string& name) {
    auto m = db.model(name);
    if (!m) throw std::runtime_error("no model '" + name + "' in " + db_path);
    return std::move(*m);
}

Network checked(Network net, const store::ModelRow& m) {
    if (m.network_fingerprint != net.fingerprint)
        throw std::runtime_error("model '" + m.name + "' was trained on network " +
                                 m.network_fingerprint + " (" + m.network_path + ") for vClass " +
                                 m.vclass + ", not on " + net.path + " (" + net.fingerprint +
                                 "); train it on this network first");
    return net;
}

double stored_move_cost(const store::ModelRow& m) {
    const auto metrics = nlohmann::json::parse(m.metrics_json.empty() ? "{}" : m.metrics_json);
    return metrics.value("move_cost", 0.0);
}

}  // namespace

graph::RouteCosts model_costs(const graph::RoadGraph& g, const store::ModelRow& m) {
    const Eigen::Map<const Eigen::VectorXd> theta(m.weights.data(),
                                                  static_cast<Eigen::Index>(m.weights.size()));
    try {
        return baselines::route_costs(m.learner, g,
                                      maxent::model_features(g, m.features, stored_move_cost(m)),
                                      theta, nlohmann::json::parse(m.parameters_json));
    } catch (const nlohmann::json::exception& e) {  // a store written by hand, or damaged
        throw std::runtime_error("model '" + m.name + "' (" + m.learner +
                                 "): its stored parameters are not valid: " + e.what());
    } catch (const std::invalid_argument& e) {
        throw std::runtime_error("model '" + m.name + "': " + e.what());
    }
}

OpenModel::OpenModel(const std::string& db_path, const std::string& name, const std::string& net)
    : db(db_path),
      row(find_model(db, db_path, name)),
      network(checked(load_network(net.empty() ? row.network_path : net, row.vclass), row)),
      theta(Eigen::Map<const Eigen::VectorXd>(row.weights.data(),
                                              static_cast<Eigen::Index>(row.weights.size()))),
      move_cost(stored_move_cost(row)) {
    if (baselines::has_route_costs(row.learner))
        m_routes.emplace(network.graph, model_costs(network.graph, row));
}

const predict::RouteModel& OpenModel::routes() const {
    if (!m_routes)
        throw std::runtime_error("model '" + row.name + "' (" + row.learner +
                                 ") has no cost per move: its routes depend on the destination "
                                 "(`routepref route` and `eval` answer for it)");
    return *m_routes;
}

const maxent::PathSums& OpenModel::path_sums() const {
    if (baselines::route_probability(row.learner) != baselines::RouteProbability::path_sums)
        throw std::runtime_error("model '" + row.name + "' (" + row.learner +
                                 ") has no distribution over routes: destination questions need "
                                 "a maxent, birl or markov model");
    return routes().path_sums();
}

std::vector<maxent::Trip> OpenModel::trips(const std::string& split) const {
    return to_trips(network.graph, db.trips(network.fingerprint, split));
}

predict::DestinationPrior OpenModel::prior() const { return prior_from_log(db, network); }

}  // namespace routepref::pipeline
