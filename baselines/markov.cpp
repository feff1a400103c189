#include "baselines/markov.hpp"

#include <cmath>
#include <stdexcept>

namespace routepref::baselines {

using graph::EdgeIndex;

MarkovCounts count_moves(const graph::RoadGraph& graph, const std::vector<maxent::Trip>& trips,
                         double alpha) {
    MarkovCounts c;
    c.alpha = alpha;
    c.moves.assign(graph.num_transitions(), 0);
    c.ends.assign(graph.num_edges(), 0);
    for (const auto& trip : trips) {
        if (trip.edges.empty()) continue;
        for (std::size_t i = 1; i < trip.edges.size(); ++i) {
            const auto t = graph.find_transition(trip.edges[i - 1], trip.edges[i]);
            if (!t)
                throw std::invalid_argument("no transition from edge '" +
                                            graph.edge_id(trip.edges[i - 1]) + "' to '" +
                                            graph.edge_id(trip.edges[i]) + "'");
            c.moves[t->value()] += 1;
        }
        c.ends[trip.edges.back().value()] += 1;
    }
    return c;
}

namespace {
// n(e) + alpha (out(e) + 1), the denominator of edge e's choices
Eigen::VectorXd denominators(const graph::RoadGraph& graph, const MarkovCounts& c) {
    const auto first_out = graph.first_out();
    Eigen::VectorXd d(static_cast<Eigen::Index>(graph.num_edges()));
    for (std::size_t e = 0; e < graph.num_edges(); ++e) {
        double n = c.ends[e];
        for (auto t = first_out[e]; t < first_out[e + 1]; ++t) n += c.moves[t];
        d[static_cast<Eigen::Index>(e)] = n + c.alpha * (first_out[e + 1] - first_out[e] + 1);
    }
    return d;
}
}  // namespace

Eigen::VectorXd move_probabilities(const graph::RoadGraph& graph, const MarkovCounts& c) {
    const auto d = denominators(graph, c);
    const auto sources = graph.transition_sources();
    Eigen::VectorXd p(static_cast<Eigen::Index>(graph.num_transitions()));
    for (std::size_t t = 0; t < graph.num_transitions(); ++t)
        p[static_cast<Eigen::Index>(t)] = (c.moves[t] + c.alpha) / d[sources[t]];
    return p;
}

Eigen::VectorXd stop_probabilities(const graph::RoadGraph& graph, const MarkovCounts& c) {
    const auto d = denominators(graph, c);
    Eigen::VectorXd p(static_cast<Eigen::Index>(graph.num_edges()));
    for (std::size_t e = 0; e < graph.num_edges(); ++e)
        p[static_cast<Eigen::Index>(e)] = (c.ends[e] + c.alpha) / d[static_cast<Eigen::Index>(e)];
    return p;
}

nlohmann::json to_json(const graph::RoadGraph& graph, const MarkovCounts& c) {
    nlohmann::json moves = nlohmann::json::array(), ends = nlohmann::json::array();
    for (std::size_t t = 0; t < c.moves.size(); ++t)
        if (c.moves[t] > 0)
            moves.push_back({graph.edge_id(graph.transition_source(graph::TransitionIndex(t))),
                             graph.edge_id(graph.transition_target(graph::TransitionIndex(t))),
                             c.moves[t]});
    for (std::size_t e = 0; e < c.ends.size(); ++e)
        if (c.ends[e] > 0) ends.push_back({graph.edge_id(EdgeIndex(e)), c.ends[e]});
    return {{"alpha", c.alpha}, {"moves", moves}, {"ends", ends}};
}

MarkovCounts markov_from_json(const graph::RoadGraph& graph, const nlohmann::json& j) {
    const auto edge = [&](const nlohmann::json& id) {
        const auto e = graph.find_edge(id.get<std::string>());
        if (!e)
            throw std::invalid_argument("Markov model: no edge '" + id.get<std::string>() +
                                        "' in this network");
        return *e;
    };
    MarkovCounts c;
    c.alpha = j.at("alpha").get<double>();
    if (!(c.alpha > 0) || !std::isfinite(c.alpha))
        throw std::invalid_argument("Markov model: alpha must be positive and finite");
    const auto count = [](const nlohmann::json& n) {
        const double v = n.get<double>();
        if (!(v >= 0) || !std::isfinite(v))
            throw std::invalid_argument("Markov model: a count must be finite and >= 0");
        return v;
    };
    c.moves.assign(graph.num_transitions(), 0);
    c.ends.assign(graph.num_edges(), 0);
    for (const auto& m : j.at("moves")) {
        const auto t = graph.find_transition(edge(m.at(0)), edge(m.at(1)));
        if (!t)
            throw std::invalid_argument("Markov model: no move from '" +
                                        m.at(0).get<std::string>() + "' to '" +
                                        m.at(1).get<std::string>() + "' in this network");
        c.moves[t->value()] = count(m.at(2));
    }
    for (const auto& n : j.at("ends")) c.ends[edge(n.at(0)).value()] = count(n.at(1));
    return c;
}

}  // namespace routepref::baselines
