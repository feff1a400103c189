#include "predict/destination.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <stdexcept>

namespace routepref::predict {

using graph::EdgeIndex;

namespace {
constexpr double kNegInf = -std::numeric_limits<double>::infinity();

}  // namespace

DestinationPrior DestinationPrior::from_counts(const std::vector<double>& counts, double alpha) {
    DestinationPrior p;
    const double total = std::accumulate(counts.begin(), counts.end(), 0.0) +
                         alpha * static_cast<double>(counts.size());
    p.log_prior.resize(counts.size());
    for (std::size_t e = 0; e < counts.size(); ++e)
        p.log_prior[e] = std::log((counts[e] + alpha) / total);
    return p;
}

DestinationPredictor::DestinationPredictor(const graph::RoadGraph& graph,
                                           const Eigen::VectorXd& edge_cost,
                                           const Eigen::VectorXd& transition_cost,
                                           DestinationPrior prior)
    : m_graph(graph),
      m_edge_cost(edge_cost),
      m_transition_cost(transition_cost),
      m_prior(std::move(prior)),
      m_from_a(graph),
      m_from_b(graph) {
    if (m_prior.log_prior.size() != graph.num_edges())
        throw std::invalid_argument("the prior does not match the network");
    for (std::size_t e = 0; e < graph.num_edges(); ++e) {
        const auto xy = graph.shape_xy(EdgeIndex(e));
        // midpoint of the two middle shape points
        const auto& a = xy[(xy.size() - 1) / 2];
        const auto& b = xy[xy.size() / 2];
        m_mid_xy.push_back({(a.x + b.x) / 2, (a.y + b.y) / 2});
        if (graph.geo_referenced()) {
            const auto ll = graph.shape_lonlat(EdgeIndex(e));
            const auto& c = ll[(ll.size() - 1) / 2];
            const auto& d = ll[ll.size() / 2];
            m_mid_lonlat.push_back({(c.lon + d.lon) / 2, (c.lat + d.lat) / 2});
        }
    }
}

std::vector<double> DestinationPredictor::posterior(const std::vector<EdgeIndex>& partial) {
    if (partial.empty()) throw std::invalid_argument("a partial trip needs at least one edge");
    const auto a = partial.front(), b = partial.back();
    if (m_from_a.solve(m_edge_cost, m_transition_cost, a.value()) != maxent::PassStatus::converged)
        throw std::runtime_error("the model's partition function diverges");
    const std::vector<double>* log_b = &m_from_a.log_paths();
    if (b != a) {
        if (m_from_b.solve(m_edge_cost, m_transition_cost, b.value()) !=
            maxent::PassStatus::converged)
            throw std::runtime_error("the model's partition function diverges");
        log_b = &m_from_b.log_paths();
    }
    const auto& log_a = m_from_a.log_paths();
    const std::size_t n = m_graph.num_edges();
    std::vector<double> logp(n, kNegInf);
    double top = kNegInf;
    for (std::size_t d = 0; d < n; ++d) {
        if ((*log_b)[d] == kNegInf || log_a[d] == kNegInf) continue;
        logp[d] = m_prior.log_prior[d] + (*log_b)[d] - log_a[d];
        top = std::max(top, logp[d]);
    }
    std::vector<double> p(n, 0.0);
    if (top == kNegInf) return p;
    double sum = 0;
    for (std::size_t d = 0; d < n; ++d) sum += p[d] = std::exp(logp[d] - top);  // log-sum-exp
    for (auto& v : p) v /= sum;
    return p;
}

std::vector<std::pair<EdgeIndex, double>> DestinationPredictor::top_k(const std::vector<double>& p,
                                                                      int k) {
    std::vector<std::uint32_t> idx(p.size());
    std::iota(idx.begin(), idx.end(), 0u);
    const auto m = std::min<std::size_t>(static_cast<std::size_t>(std::max(k, 0)), idx.size());
    std::partial_sort(idx.begin(), idx.begin() + static_cast<std::ptrdiff_t>(m), idx.end(),
                      [&](auto x, auto y) { return p[x] > p[y] || (p[x] == p[y] && x < y); });
    std::vector<std::pair<EdgeIndex, double>> out;
    for (std::size_t i = 0; i < m; ++i) out.emplace_back(EdgeIndex(idx[i]), p[idx[i]]);
    return out;
}

std::vector<Area> DestinationPredictor::areas(const std::vector<double>& p, double cell_m) const {
    struct Acc {
        double mass = 0, x = 0, y = 0;
    };
    std::map<std::pair<int, int>, Acc> cells;
    for (std::size_t e = 0; e < p.size(); ++e) {
        if (p[e] <= 0) continue;
        const auto xy = m_mid_xy[e];
        auto& c = cells[{static_cast<int>(std::floor(xy.x / cell_m)),
                         static_cast<int>(std::floor(xy.y / cell_m))}];
        const double lon = m_graph.geo_referenced() ? m_mid_lonlat[e].lon : xy.x;
        const double lat = m_graph.geo_referenced() ? m_mid_lonlat[e].lat : xy.y;
        c.mass += p[e], c.x += p[e] * lon, c.y += p[e] * lat;
    }
    std::vector<Area> out;
    for (const auto& [key, c] : cells)
        out.push_back({c.x / c.mass, c.y / c.mass, c.mass, key.first, key.second});
    std::stable_sort(out.begin(), out.end(),
                     [](const Area& a, const Area& b) { return a.probability > b.probability; });
    return out;
}

graph::XY DestinationPredictor::centroid_xy(const std::vector<double>& p) const {
    graph::XY c{0, 0};
    double mass = 0;
    for (std::size_t e = 0; e < p.size(); ++e) {
        if (p[e] <= 0) continue;
        c.x += p[e] * m_mid_xy[e].x, c.y += p[e] * m_mid_xy[e].y, mass += p[e];
    }
    if (mass > 0) c.x /= mass, c.y /= mass;
    return c;
}

}  // namespace routepref::predict
