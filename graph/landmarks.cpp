#include "graph/landmarks.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "graph/edge_search.hpp"

namespace routepref::graph {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr float kInfF = std::numeric_limits<float>::infinity();

float round_up(double x) {
    float f = static_cast<float>(x);
    if (static_cast<double>(f) < x) f = std::nextafter(f, kInfF);
    return f;
}
float round_down(double x) {
    float f = static_cast<float>(x);
    if (static_cast<double>(f) > x) f = std::nextafter(f, -kInfF);
    return f;
}
}  // namespace

Landmarks::Landmarks(const RoadGraph& graph, const Eigen::VectorXd& edge_cost,
                     const Eigen::VectorXd& transition_cost, int count) {
    const std::size_t n = graph.num_edges();
    const auto components = strong_components(graph);
    std::vector<std::uint32_t> pool;
    for (std::uint32_t e = 0; e < n; ++e)
        if (components.component[e] == 0) pool.push_back(e);
    if (pool.empty() || count <= 0) return;
    m_count = std::min(static_cast<std::size_t>(count), pool.size());
    m_from_up.assign(n * m_count, kInfF);
    m_to_down.assign(n * m_count, kInfF);

    const auto cost = [&](std::uint32_t t, std::uint32_t a) {
        return transition_cost[t] + edge_cost[a];
    };
    const auto no_bound = [](std::uint32_t) { return 0.0; };
    const auto everything = [](EdgeIndex, double) { return EdgeSearch::Next::expand; };
    EdgeSearch forward(graph), backward(graph, EdgeSearch::Direction::backward);
    // The first landmark is the edge farthest from the component's first edge; each next one
    // the edge whose nearest landmark, by d(L, v) + d(v, L), is farthest (first of equals).
    const auto farthest = [&](const std::vector<double>& separation) {
        std::uint32_t best = pool.front();
        for (auto e : pool)
            if (separation[e] > separation[best]) best = e;
        return best;
    };
    std::vector<double> separation(n, kInf);
    forward.start_at(EdgeIndex(pool.front()));
    forward.run(cost, no_bound, everything);
    for (auto e : pool) separation[e] = forward.distance(EdgeIndex(e));
    for (std::size_t i = 0; i < m_count; ++i) {
        const auto landmark = farthest(separation);
        m_landmarks.emplace_back(landmark);
        // the two searches of a landmark at once (the next landmark needs both)
#pragma omp parallel sections num_threads(2)
        {
#pragma omp section
            {
                forward.start_at(EdgeIndex(landmark));
                forward.run(cost, no_bound, everything);
            }
#pragma omp section
            {
                backward.start_at(EdgeIndex(landmark));
                backward.run(cost, no_bound, everything);
            }
        }
        for (std::size_t v = 0; v < n; ++v) {
            const double from = forward.distance(EdgeIndex(v)),
                         to = backward.distance(EdgeIndex(v));
            m_from_up[v * m_count + i] = round_up(from);
            m_to_down[v * m_count + i] = round_down(to);
            if (i == 0) separation[v] = kInf;
            separation[v] = std::min(separation[v], from + to);
        }
    }
}

double Landmarks::bound(std::size_t v, std::size_t i, double to_from, double to_to) const {
    const double from = m_from_up[v * m_count + i], to = m_to_down[v * m_count + i];
    double b = 0;
    if (std::isfinite(to_from) && std::isfinite(from)) b = std::max(b, to_from - from);
    if (std::isfinite(to) && std::isfinite(to_to)) b = std::max(b, to - to_to);
    return b;
}

Heuristic Landmarks::towards(EdgeIndex from, EdgeIndex to, int active) const {
    struct Term {
        std::size_t landmark;
        double to_from, to_to;  // lower bound on d(L, to), upper bound on d(to, L)
    };
    std::vector<Term> terms;
    for (std::size_t i = 0; i < m_count; ++i) {
        const auto at = to.value() * m_count + i;
        // the stored roundings point the wrong way for the target's own distances: step one
        // float further (an infinite distance stays infinite: no information)
        const float from = m_from_up[at], to_l = m_to_down[at];
        terms.push_back({i, std::isfinite(from) ? std::nextafter(from, -kInfF) : kInf,
                         std::nextafter(to_l, kInfF)});
    }
    // the landmarks that bound the query best at its start, first of equals
    std::vector<double> at_start(terms.size());
    for (std::size_t i = 0; i < terms.size(); ++i)
        at_start[i] = bound(from.value(), i, terms[i].to_from, terms[i].to_to);
    std::vector<std::size_t> order(terms.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(),
                     [&](auto a, auto b) { return at_start[a] > at_start[b]; });
    std::vector<Term> chosen;
    for (std::size_t i = 0; i < order.size() && i < static_cast<std::size_t>(std::max(active, 1));
         ++i)
        chosen.push_back(terms[order[i]]);
    return [this, chosen = std::move(chosen)](EdgeIndex e) {
        double b = 0;
        for (const auto& t : chosen)
            b = std::max(b, bound(e.value(), t.landmark, t.to_from, t.to_to));
        return b;
    };
}

}  // namespace routepref::graph
