#include "pipeline/evaluation.hpp"

#include <iostream>

#include "graph/features.hpp"

namespace routepref::pipeline {

using nlohmann::json;

EvaluationReport evaluate_model(const OpenModel& m, const std::string& split) {
    const auto& g = m.network.graph;
    const auto test = m.trips(split);
    if (test.empty())
        throw std::runtime_error("no '" + split + "' trips for this network in " + m.db.path());
    std::cerr << "evaluating '" << m.row.name << "' on " << test.size() << " " << split
              << " trips ...\n";
    const predict::RouteModel fastest(g, graph::compute_features(g, {"travel_time"}),
                                      Eigen::VectorXd::Ones(1));
    const predict::RouteModel shortest(g, graph::compute_features(g, {"length"}),
                                       Eigen::VectorXd::Ones(1));
    EvaluationReport r{m.row.name, split, test.size(), {}, {}};
    r.routes = {
        predict::evaluate_routes(g, "model", predict::most_likely_routes(m.routes), test,
                                 &m.routes),
        predict::evaluate_routes(g, "shortest_time", predict::most_likely_routes(fastest), test),
        predict::evaluate_routes(g, "shortest_distance", predict::most_likely_routes(shortest),
                                 test)};
    const auto prior = m.prior();
    predict::DestinationPredictor predictor(g, m.routes.path_sums(), prior);
    r.destinations =
        predict::evaluate_destinations(g, predictor, prior, test, {0.2, 0.4, 0.6, 0.8});
    return r;
}

json EvaluationReport::to_json() const {
    json out = {{"model", model},
                {"trips", split},
                {"n", trips},
                {"routes", json::array()},
                {"destinations", json::array()}};
    for (const auto& r : routes)
        out["routes"].push_back(
            {{"method", r.method},
             {"distance_match", r.distance_match},
             {"share_90", r.share_90},
             {"exact", r.exact},
             {"nll_per_trip", r.nll_per_trip ? json(*r.nll_per_trip) : json(nullptr)},
             {"trips", r.trips}});
    for (const auto& d : destinations)
        out["destinations"].push_back({{"method", d.method},
                                       {"fraction", d.fraction},
                                       {"top1", d.top1},
                                       {"top5", d.top5},
                                       {"mean_error_m", d.mean_error_m},
                                       {"trips", d.trips}});
    return out;
}

}  // namespace routepref::pipeline
