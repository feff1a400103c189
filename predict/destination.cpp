#include "predict/destination.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <unordered_map>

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
                                           const maxent::PathSums& sums, DestinationPrior prior)
    : m_graph(graph), m_sums(sums), m_prior(std::move(prior)) {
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

std::vector<double> DestinationPredictor::posterior(const std::vector<EdgeIndex>& partial) const {
    if (partial.empty()) throw std::invalid_argument("a partial trip needs at least one edge");
    const auto a = partial.front(), b = partial.back();
    const std::size_t n = m_graph.num_edges();
    maxent::LongBlock rows(n, 2);  // column 0: G(A, .), column 1: G(B, .)
    rows(a.value(), 0) = 1;
    rows(b.value(), 1) = 1;
    m_sums.solve_transposed(rows);
    // A MaxEnt trip ends on its first arrival at its destination: an edge the trip has passed
    // before its current one cannot be where it is going.
    std::vector<char> passed(n, 0);
    for (std::size_t i = 0; i + 1 < partial.size(); ++i) passed[partial[i].value()] = 1;
    std::vector<double> logp(n, kNegInf);
    double top = kNegInf;
    for (std::size_t d = 0; d < n; ++d) {
        const long double from_a = rows(d, 0), from_b = rows(d, 1);
        if (passed[d] || !(from_a > 0) || !(from_b > 0)) continue;
        // one logl of the ratio (x87's logl is slow), two where the ratio leaves the range
        const long double ratio = from_b / from_a;
        logp[d] =
            m_prior.log_prior[d] + static_cast<double>(ratio > 0 && std::isfinite(ratio)
                                                           ? std::log(ratio)
                                                           : std::log(from_b) - std::log(from_a));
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
    // a hash map while summing (one lookup per edge), then the cells in key order, so that
    // equally probable areas come out in a fixed order
    std::unordered_map<std::uint64_t, Acc> by_key;
    const auto key_of = [](int cx, int cy) {
        return (std::uint64_t{static_cast<std::uint32_t>(cx)} << 32) |
               static_cast<std::uint32_t>(cy);
    };
    for (std::size_t e = 0; e < p.size(); ++e) {
        if (p[e] <= 0) continue;
        const auto xy = m_mid_xy[e];
        auto& c = by_key[key_of(static_cast<int>(std::floor(xy.x / cell_m)),
                                static_cast<int>(std::floor(xy.y / cell_m)))];
        const double lon = m_graph.geo_referenced() ? m_mid_lonlat[e].lon : xy.x;
        const double lat = m_graph.geo_referenced() ? m_mid_lonlat[e].lat : xy.y;
        c.mass += p[e], c.x += p[e] * lon, c.y += p[e] * lat;
    }
    std::vector<std::pair<std::pair<int, int>, Acc>> cells;
    for (const auto& [key, c] : by_key)
        cells.push_back({{static_cast<int>(static_cast<std::uint32_t>(key >> 32)),
                          static_cast<int>(static_cast<std::uint32_t>(key))},
                         c});
    std::sort(cells.begin(), cells.end(),
              [](const auto& a, const auto& b) { return a.first < b.first; });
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
