#include "predict/route_model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <set>
#include <stdexcept>

#include "maxent/sampler.hpp"

namespace routepref::predict {

using graph::EdgeIndex;

RouteModel::RouteModel(const graph::RoadGraph& graph, const graph::FeatureMatrices& features,
                       const Eigen::VectorXd& theta)
    : m_graph(graph) {
    graph::costs(features, theta, m_edge_cost, m_transition_cost);
    if ((m_edge_cost.array() < 0).any() || (m_transition_cost.array() < 0).any())
        throw std::invalid_argument("the model gives negative costs");
}

RouteModel::RouteModel(const graph::RoadGraph& graph, graph::RouteCosts costs)
    : m_graph(graph),
      m_edge_cost(std::move(costs.edge)),
      m_transition_cost(std::move(costs.transition)) {
    if (static_cast<std::size_t>(m_edge_cost.size()) != graph.num_edges() ||
        static_cast<std::size_t>(m_transition_cost.size()) != graph.num_transitions())
        throw std::invalid_argument("route costs do not match the network's edges and transitions");
    if (!(m_edge_cost.array() >= 0).all() || !(m_transition_cost.array() >= 0).all())
        throw std::invalid_argument("the model gives negative costs");
}

const graph::Landmarks& RouteModel::landmarks() const {
    std::call_once(m_landmarks_once, [&] {
        m_landmarks = std::make_unique<graph::Landmarks>(m_graph, m_edge_cost, m_transition_cost);
    });
    return *m_landmarks;
}

std::optional<graph::Path> RouteModel::most_likely(EdgeIndex from, EdgeIndex to) const {
    return graph::shortest_path(m_graph, m_edge_cost, m_transition_cost, from, to,
                                landmarks().towards(from, to));
}

const maxent::PathSums& RouteModel::path_sums() const {
    std::call_once(m_sums_once, [&] {
        m_sums = std::make_unique<maxent::PathSums>(m_graph, m_edge_cost, m_transition_cost);
    });
    if (!m_sums->convergent())
        throw std::runtime_error(
            "the model's partition function diverges: its weights make cycles too cheap");
    return *m_sums;
}

maxent::LongBlock RouteModel::towards(EdgeIndex to) const {
    maxent::LongBlock z(m_graph.num_edges(), 1);
    z(to.value(), 0) = 1;
    path_sums().solve(z);
    return z;
}

double RouteModel::log_partition(EdgeIndex from, EdgeIndex to) const {
    // log Z(from, to) = log G(from, to) - log G(to, to). The likelihood's fast path
    // (maxent/likelihood.cpp): in doubles for s G, s = 2^797 where the double factors are
    // complete, exact while s G(from, to) stays above 1e-250 (values lost below 1e-308
    // elsewhere cannot matter then); else in long double.
    const auto& sums = path_sums();
    const double s = sums.double_factors_complete() ? 0x1p797 : 1.0;
    const auto [g, g_to] = sums.from_and_to(from, to, s);
    if (g > 1e-250 && std::isfinite(g) && std::isfinite(g_to)) return std::log(g) - std::log(g_to);
    const auto [lg, lg_to] = sums.from_and_to(from, to, 1.0L);
    if (!(lg > 0)) return -std::numeric_limits<double>::infinity();
    return static_cast<double>(std::log(lg) - std::log(lg_to));
}

double RouteModel::cost(const std::vector<EdgeIndex>& edges) const {
    double c = 0;
    for (std::size_t i = 1; i < edges.size(); ++i) {
        const auto t = m_graph.find_transition(edges[i - 1], edges[i]);
        if (!t)
            throw std::invalid_argument("no transition from '" + m_graph.edge_id(edges[i - 1]) +
                                        "' to '" + m_graph.edge_id(edges[i]) + "'");
        c += m_transition_cost[t->value()] + m_edge_cost[edges[i].value()];
    }
    return c;
}

double RouteModel::probability(const std::vector<EdgeIndex>& edges) const {
    if (edges.empty()) return 0;
    if (std::find(edges.begin(), edges.end() - 1, edges.back()) != edges.end() - 1)
        return 0;  // the destination absorbs: such a path cannot happen
    return std::exp(-cost(edges) - log_partition(edges.front(), edges.back()));
}

std::vector<ScoredRoute> RouteModel::alternatives(EdgeIndex from, EdgeIndex to, int k,
                                                  std::uint64_t seed) const {
    std::vector<ScoredRoute> out;
    const auto best = most_likely(from, to);
    if (!best || k <= 0) return out;
    const double log_z_to = log_partition(from, to);
    auto score = [&](std::vector<EdgeIndex> edges) {
        ScoredRoute r;
        r.cost = cost(edges);
        r.probability = std::exp(-r.cost - log_z_to);
        r.edges = std::move(edges);
        return r;
    };
    std::set<std::vector<EdgeIndex>> seen = {best->edges};
    out.push_back(score(best->edges));
    if (k == 1) return out;  // no alternatives to draw: no long double column needed
    const auto z = towards(to);
    std::mt19937_64 rng(seed);
    // A fixed number of draws, then the k most probable distinct routes among them: likely
    // alternatives are drawn early and often, so the ranking is stable.
    const int budget = std::max(200, 50 * k);
    for (int draws = 0; k > 1 && draws < budget; ++draws) {
        auto path = maxent::sample_path(m_graph, path_sums(), z, 0, from, to, rng,
                                        20 * m_graph.num_edges());
        if (path.empty() || !seen.insert(path).second) continue;
        out.push_back(score(std::move(path)));
    }
    std::stable_sort(out.begin() + 1, out.end(),
                     [](const auto& a, const auto& b) { return a.probability > b.probability; });
    if (out.size() > static_cast<std::size_t>(k)) out.resize(static_cast<std::size_t>(k));
    return out;
}

std::vector<std::pair<EdgeIndex, double>> RouteModel::next_edge_probabilities(EdgeIndex at,
                                                                              EdgeIndex to) const {
    const auto z = towards(to);
    const auto& m = path_sums().move_weights();
    std::vector<std::pair<EdgeIndex, double>> out;
    const auto first_out = m_graph.first_out();
    const auto targets = m_graph.transition_targets();
    // P(k -> a) = m(k, a) z(a) / z(k), with z(k) the sum over k's moves (none out of `to`)
    long double total = 0;
    for (auto t = first_out[at.value()]; t < first_out[at.value() + 1]; ++t)
        total += m[t] * z(targets[t], 0);
    for (auto t = first_out[at.value()]; t < first_out[at.value() + 1]; ++t)
        out.emplace_back(
            EdgeIndex(targets[t]),
            at == to || !(total > 0) ? 0.0 : static_cast<double>(m[t] * z(targets[t], 0) / total));
    return out;
}

std::vector<EdgeIndex> RouteModel::most_probable_next_edges(
    const std::vector<EdgeIndex>& route) const {
    std::vector<EdgeIndex> out;
    if (route.size() < 2) return out;
    const auto z = towards(route.back());
    const auto& m = path_sums().move_weights();
    const auto first_out = m_graph.first_out();
    const auto targets = m_graph.transition_targets();
    for (std::size_t i = 0; i + 1 < route.size(); ++i) {
        // argmax over k's moves of m(k, a) z(a): P(k -> a) without its common denominator
        long double best = 0;
        EdgeIndex choice(EdgeIndex::kInvalid);
        const auto k = route[i].value();
        for (auto t = first_out[k]; t < first_out[k + 1]; ++t)
            if (const long double w = m[t] * z(targets[t], 0); w > best)
                best = w, choice = EdgeIndex(targets[t]);
        out.push_back(choice);
    }
    return out;
}

RouteModel one_feature_model(const graph::RoadGraph& graph, const std::string& feature) {
    return RouteModel(graph, graph::compute_features(graph, {feature}), Eigen::VectorXd::Ones(1));
}

}  // namespace routepref::predict
