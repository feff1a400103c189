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
    // A* bound: a path from the end of edge e to the start of t covers the straight line
    // between them with the shapes of the edges it enters plus the junction gaps between
    // them. Each edge i "owns" its shape length plus its largest outgoing gap, so the cost
    // per metre is at least min_i cost_i / (shape_i + gap_i); the gap at e's own end is
    // subtracted from the distance.
    const auto n = graph.num_edges();
    m_max_gap.assign(n, 0.0);
    for (std::size_t t = 0; t < graph.num_transitions(); ++t) {
        const graph::TransitionIndex ti(static_cast<std::uint32_t>(t));
        const auto k = graph.transition_source(ti), a = graph.transition_target(ti);
        const auto p = graph.shape_xy(k).back(), q = graph.shape_xy(a).front();
        m_max_gap[k.value()] = std::max(m_max_gap[k.value()], std::hypot(p.x - q.x, p.y - q.y));
    }
    m_cost_per_metre = std::numeric_limits<double>::infinity();
    for (std::size_t e = 0; e < n; ++e) {
        const double extent = graph::polyline_length_m(graph.shape_xy(EdgeIndex(e))) + m_max_gap[e];
        if (extent > 0) m_cost_per_metre = std::min(m_cost_per_metre, m_edge_cost[e] / extent);
    }
    if (!std::isfinite(m_cost_per_metre)) m_cost_per_metre = 0;
}

graph::Heuristic RouteModel::heuristic(EdgeIndex to) const {
    const auto goal = m_graph.shape_xy(to).front();
    return [this, goal](EdgeIndex e) {
        const auto p = m_graph.shape_xy(e).back();
        const double d = std::hypot(p.x - goal.x, p.y - goal.y) - m_max_gap[e.value()];
        return d > 0 ? m_cost_per_metre * d : 0.0;
    };
}

std::optional<graph::Path> RouteModel::most_likely(EdgeIndex from, EdgeIndex to) const {
    return graph::shortest_path(m_graph, m_edge_cost, m_transition_cost, from, to,
                                m_cost_per_metre > 0 ? heuristic(to) : graph::Heuristic{});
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

namespace {
// log Z(from, to) = log G(from, to) - log G(to, to), from the column G(., to).
double log_z(const maxent::LongBlock& towards_to, EdgeIndex from, EdgeIndex to) {
    const long double g = towards_to(from.value(), 0);
    if (!(g > 0)) return -std::numeric_limits<double>::infinity();
    return static_cast<double>(std::log(g) - std::log(towards_to(to.value(), 0)));
}
}  // namespace

double RouteModel::log_partition(EdgeIndex from, EdgeIndex to) const {
    // The likelihood's fast path (maxent/likelihood.cpp): a solve in doubles for s G(., to),
    // s = 2^797 where the double factors are complete, exact while s G(from, to) stays above
    // 1e-250 (values lost below 1e-308 elsewhere cannot matter then); else in long double.
    const auto& sums = path_sums();
    const double s = sums.double_factors_complete() ? 0x1p797 : 1.0;
    maxent::Block z(m_graph.num_edges(), 1);
    z(to.value(), 0) = s;
    sums.solve(z);
    const double g = z(from.value(), 0), g_to = z(to.value(), 0);
    if (g > 1e-250 && std::isfinite(g) && std::isfinite(g_to)) return std::log(g) - std::log(g_to);
    return log_z(towards(to), from, to);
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
