#include "graph/features.hpp"

#include <stdexcept>

namespace routepref::graph {

namespace {

constexpr const char* kTurnNames[kTurnClassCount] = {"turn_straight", "turn_left", "turn_right",
                                                     "turn_uturn"};

double edge_feature(const RoadGraph& g, EdgeIndex e, const std::string& name) {
    if (name == "travel_time") return g.travel_time_s(e);
    if (name == "length") return g.length_m(e);
    if (name == "lanes") return g.lanes(e);
    if (name == "traffic_light") return g.traffic_light(e) ? 1.0 : 0.0;
    const std::string cls(to_string(g.road_class(e)));
    if (name.starts_with("class_")) return name.substr(6) == cls ? 1.0 : 0.0;
    if (name.starts_with("time_")) return name.substr(5) == cls ? g.travel_time_s(e) : 0.0;
    throw std::logic_error("not an edge feature: " + name);
}

}  // namespace

std::vector<std::string> all_feature_names() {
    std::vector<std::string> names = {"travel_time", "length", "lanes", "traffic_light"};
    for (RoadClass c : all_road_classes()) names.push_back("class_" + std::string(to_string(c)));
    for (RoadClass c : all_road_classes()) names.push_back("time_" + std::string(to_string(c)));
    for (const char* t : kTurnNames) names.emplace_back(t);
    return names;
}

FeatureKind feature_kind(const std::string& name) {
    for (const char* t : kTurnNames)
        if (name == t) return FeatureKind::transition;
    for (const auto& known : all_feature_names())
        if (name == known) return FeatureKind::edge;
    std::string list;
    for (const auto& known : all_feature_names()) list += (list.empty() ? "" : ", ") + known;
    throw std::invalid_argument("unknown feature '" + name + "' (known: " + list + ")");
}

FeatureMatrices compute_features(const RoadGraph& graph, const std::vector<std::string>& names) {
    FeatureMatrices f;
    f.names = names;
    for (std::size_t j = 0; j < names.size(); ++j) {
        for (std::size_t i = 0; i < j; ++i)
            if (names[i] == names[j])
                throw std::invalid_argument("feature '" + names[j] + "' listed twice");
        (feature_kind(names[j]) == FeatureKind::edge ? f.edge_columns : f.transition_columns)
            .push_back(static_cast<int>(j));
    }
    const auto ne = graph.num_edges(), nt = graph.num_transitions();
    f.edge.resize(ne, f.edge_columns.size());
    for (std::size_t e = 0; e < ne; ++e)
        for (std::size_t c = 0; c < f.edge_columns.size(); ++c)
            f.edge(e, c) = edge_feature(graph, EdgeIndex(e), names[f.edge_columns[c]]);
    f.transition.resize(nt, f.transition_columns.size());
    for (std::size_t t = 0; t < nt; ++t) {
        const auto turn = static_cast<std::size_t>(graph.turn(TransitionIndex(t)));
        for (std::size_t c = 0; c < f.transition_columns.size(); ++c)
            f.transition(t, c) = names[f.transition_columns[c]] == kTurnNames[turn] ? 1.0 : 0.0;
    }
    return f;
}

void weight_costs(const FeatureMatrices& features, const Eigen::VectorXd& theta,
                  Eigen::VectorXd& edge_cost, Eigen::VectorXd& transition_cost) {
    Eigen::VectorXd te(features.edge_columns.size()), tt(features.transition_columns.size());
    for (std::size_t c = 0; c < features.edge_columns.size(); ++c)
        te[c] = theta[features.edge_columns[c]];
    for (std::size_t c = 0; c < features.transition_columns.size(); ++c)
        tt[c] = theta[features.transition_columns[c]];
    edge_cost = features.edge * te;
    transition_cost = features.transition.cols()
                          ? Eigen::VectorXd(features.transition * tt)
                          : Eigen::VectorXd::Zero(features.transition.rows());
}

void costs(const FeatureMatrices& features, const Eigen::VectorXd& theta,
           Eigen::VectorXd& edge_cost, Eigen::VectorXd& transition_cost) {
    weight_costs(features, theta, edge_cost, transition_cost);
    edge_cost.array() += features.move_cost;
}

}  // namespace routepref::graph
