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
    const auto fastest = predict::one_feature_model(g, "travel_time");
    const auto shortest = predict::one_feature_model(g, "length");
    EvaluationReport r{m.row.name, split, test.size(), {}, {}, {}};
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
    r.next_edges = predict::evaluate_next_edges(g, m.routes, fastest, test);
    return r;
}

json EvaluationReport::to_json() const {
    json out = {{"model", model},
                {"trips", split},
                {"n", trips},
                {"routes", json::array()},
                {"destinations", json::array()},
                {"next_edges", json::array()}};
    for (const auto& r : routes) out["routes"].push_back(predict::to_json(r));
    for (const auto& d : destinations) out["destinations"].push_back(predict::to_json(d));
    for (const auto& n : next_edges) out["next_edges"].push_back(predict::to_json(n));
    return out;
}

}  // namespace routepref::pipeline
