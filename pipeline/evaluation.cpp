#include "pipeline/evaluation.hpp"

#include <chrono>
#include <iostream>
#include <optional>

#include "baselines/learner.hpp"
#include "graph/features.hpp"
#include "maxent/move_cost.hpp"
#include "pipeline/trip_log.hpp"

namespace routepref::pipeline {

using nlohmann::json;

namespace {
// The baselines' routes: shortest time, then shortest distance.
std::vector<predict::RouteMetrics> shortest_routes(const graph::RoadGraph& g,
                                                   const std::vector<maxent::Trip>& test) {
    const auto fastest = predict::one_feature_model(g, "travel_time");
    const auto shortest = predict::one_feature_model(g, "length");
    return {
        predict::evaluate_routes(g, "shortest_time", predict::most_likely_routes(fastest), test),
        predict::evaluate_routes(g, "shortest_distance", predict::most_likely_routes(shortest),
                                 test)};
}
}  // namespace

EvaluationReport evaluate_model(const OpenModel& m, const std::string& split) {
    const auto& g = m.network.graph;
    const auto test = m.trips(split);
    if (test.empty())
        throw std::runtime_error("no '" + split + "' trips for this network in " + m.db.path());
    std::cerr << "evaluating '" << m.row.name << "' on " << test.size() << " " << split
              << " trips ...\n";
    const auto fastest = predict::one_feature_model(g, "travel_time");
    EvaluationReport r{m.row.name, split, test.size(), {}, {}, {}, {}};
    r.routes = {
        model_route_metrics(g, m.row, m.has_routes() ? &m.routes() : nullptr, test, "model")};
    for (auto& b : shortest_routes(g, test)) r.routes.push_back(std::move(b));
    // destinations and next edges need the model's path sums
    if (baselines::route_probability(m.row.learner) != baselines::RouteProbability::path_sums) {
        r.not_evaluated = "destinations and next edges: " + m.row.learner +
                          "'s model has no distribution over whole routes";
        return r;
    }
    const auto prior = m.prior();
    predict::DestinationPredictor predictor(g, m.path_sums(), prior);
    r.destinations =
        predict::evaluate_destinations(g, predictor, prior, test, {0.2, 0.4, 0.6, 0.8});
    r.next_edges = predict::evaluate_next_edges(g, m.routes(), fastest, test);
    return r;
}

predict::RouteMetrics model_route_metrics(const graph::RoadGraph& g, const store::ModelRow& row,
                                          const predict::RouteModel* routes,
                                          const std::vector<maxent::Trip>& test,
                                          const std::string& method) {
    const auto kind = baselines::route_probability(row.learner);
    if (routes && kind != baselines::RouteProbability::local_policy)  // the costs say it all
        return predict::evaluate_routes(
            g, method, predict::most_likely_routes(*routes), test,
            kind == baselines::RouteProbability::path_sums ? routes : nullptr);
    const auto parameters = json::parse(row.parameters_json);
    const auto f = maxent::model_features(g, row.features,
                                          json::parse(row.metrics_json).value("move_cost", 0.0));
    auto metrics =
        predict::evaluate_routes(g, method,
                                 routes ? predict::most_likely_routes(*routes)
                                        : baselines::own_router(row.learner, g, f, parameters),
                                 test);
    if (kind == baselines::RouteProbability::local_policy && metrics.trips) {
        const Eigen::Map<const Eigen::VectorXd> theta(
            row.weights.data(), static_cast<Eigen::Index>(row.weights.size()));
        std::vector<maxent::Trip> scored;  // as evaluate_routes counts them
        for (const auto& t : test)
            if (t.edges.size() >= 2) scored.push_back(t);
        metrics.nll_per_trip =
            baselines::local_policy_nll(row.learner, g, f, theta, parameters, scored) /
            static_cast<double>(metrics.trips);
    }
    return metrics;
}

ComparisonReport compare_learners(store::Database& db, const Network& net,
                                  const std::vector<std::string>& learners,
                                  const TrainSettings& settings, const std::string& split) {
    const auto& g = net.graph;
    const auto test = to_trips(g, db.trips(net.fingerprint, split));
    if (test.empty())
        throw std::runtime_error("no '" + split + "' trips for this network in " + db.path());
    for (const auto& l : learners) baselines::check_learner(l);
    ComparisonReport r;
    r.split = split;
    r.trips = test.size();
    TrainRun quiet;  // not saved; progress on stderr
    quiet.save = false;
    for (const auto& learner : learners) {
        TrainSettings s = settings;
        s.learner = learner;
        s.model = "eval-" + learner;
        s.checkpoint.clear();
        const auto start = std::chrono::steady_clock::now();
        const auto trained = train_into(db, net, s, quiet);
        const double seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        r.train_trips = trained.train_trips;
        std::cerr << "evaluating " << learner << " on " << test.size() << " " << split
                  << " trips ...\n";
        std::optional<predict::RouteModel> routes;
        if (baselines::has_route_costs(learner)) routes.emplace(g, model_costs(g, trained.model));
        r.learners.push_back(
            {learner,
             model_route_metrics(g, trained.model, routes ? &*routes : nullptr, test, learner),
             seconds, trained.learner_report});
    }
    r.baselines = shortest_routes(g, test);
    return r;
}

json ComparisonReport::to_json() const {
    json out = {{"trips", split},
                {"n", trips},
                {"train_trips", train_trips},
                {"learners", json::array()},
                {"baselines", json::array()}};
    for (const auto& l : learners) {
        auto row = predict::to_json(l.routes);
        row["learner"] = l.learner;
        row["train_seconds"] = l.train_seconds;
        row["report"] = l.report;
        out["learners"].push_back(row);
    }
    for (const auto& b : baselines) out["baselines"].push_back(predict::to_json(b));
    return out;
}

json EvaluationReport::to_json() const {
    json out = {{"model", model},
                {"trips", split},
                {"n", trips},
                {"routes", json::array()},
                {"destinations", json::array()},
                {"next_edges", json::array()}};
    if (!not_evaluated.empty()) out["not_evaluated"] = not_evaluated;
    for (const auto& r : routes) out["routes"].push_back(predict::to_json(r));
    for (const auto& d : destinations) out["destinations"].push_back(predict::to_json(d));
    for (const auto& n : next_edges) out["next_edges"].push_back(predict::to_json(n));
    return out;
}

}  // namespace routepref::pipeline
