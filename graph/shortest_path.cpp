#include "graph/shortest_path.hpp"

#include <algorithm>
#include <boost/graph/adjacency_list.hpp>
#include <boost/graph/strong_components.hpp>
#include <cmath>
#include <limits>
#include <numbers>
#include <span>

#include "graph/edge_search.hpp"

namespace routepref::graph {

std::optional<Path> shortest_path(const RoadGraph& graph, const Eigen::VectorXd& edge_cost,
                                  const Eigen::VectorXd& transition_cost, EdgeIndex from,
                                  EdgeIndex to, const Heuristic& heuristic) {
    EdgeSearch search(graph);
    const auto cost = [&](std::uint32_t t, std::uint32_t a) {
        return transition_cost[t] + edge_cost[a];
    };
    const auto h = [&](std::uint32_t e) { return heuristic ? heuristic(EdgeIndex(e)) : 0.0; };
    search.start_at(from);
    search.run(cost, h, [&](EdgeIndex e, double) {
        return e == to ? EdgeSearch::Next::stop : EdgeSearch::Next::expand;
    });
    if (search.distance(to) == EdgeSearch::kInf) return std::nullopt;
    Path path;
    path.cost = search.distance(to);
    for (auto e = to; e.valid(); e = search.parent(e)) {
        path.edges.push_back(e);
        if (e == from) break;
    }
    std::reverse(path.edges.begin(), path.edges.end());
    return path;
}

Components strong_components(const RoadGraph& graph) {
    using G = boost::adjacency_list<boost::vecS, boost::vecS, boost::directedS>;
    G g(graph.num_edges());
    const auto targets = graph.transition_targets();
    for (std::size_t t = 0; t < graph.num_transitions(); ++t)
        boost::add_edge(graph.transition_source(TransitionIndex(t)).value(), targets[t], g);
    Components c;
    std::vector<int> raw(graph.num_edges());
    c.count = boost::strong_components(g, raw.data());
    // Renumber by size, largest first, ties by first edge, so that output is stable.
    std::vector<std::size_t> size(c.count, 0);
    for (int r : raw) ++size[r];
    std::vector<std::uint32_t> order(c.count);
    for (std::uint32_t i = 0; i < c.count; ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(), [&](auto a, auto b) { return size[a] > size[b]; });
    std::vector<std::uint32_t> rank(c.count);
    for (std::uint32_t i = 0; i < c.count; ++i) rank[order[i]] = i;
    c.component.resize(graph.num_edges());
    for (std::size_t e = 0; e < raw.size(); ++e) c.component[e] = rank[raw[e]];
    c.largest_size = c.count ? size[order[0]] : 0;
    return c;
}

namespace {

// Local equirectangular metres around the query point: exact enough for snapping.
constexpr double kRad = std::numbers::pi / 180.0, kEarthR = 6371008.8;

// The distance in metres from `point` to an edge's shape, scaled by kx, ky metres per degree.
double distance_to_shape(std::span<const LonLat> shape, LonLat point, double kx, double ky) {
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i + 1 < shape.size(); ++i) {
        const double ax = (shape[i].lon - point.lon) * kx, ay = (shape[i].lat - point.lat) * ky;
        const double bx = (shape[i + 1].lon - point.lon) * kx,
                     by = (shape[i + 1].lat - point.lat) * ky;
        const double dx = bx - ax, dy = by - ay, len2 = dx * dx + dy * dy;
        const double s = len2 > 0 ? std::clamp(-(ax * dx + ay * dy) / len2, 0.0, 1.0) : 0.0;
        best = std::min(best, std::hypot(ax + s * dx, ay + s * dy));
    }
    return best;
}

}  // namespace

std::optional<Snap> nearest_edge(const RoadGraph& graph, LonLat point) {
    if (!graph.geo_referenced()) return std::nullopt;
    const double kx = kEarthR * kRad * std::cos(point.lat * kRad), ky = kEarthR * kRad;
    std::optional<Snap> best;
    for (std::size_t e = 0; e < graph.num_edges(); ++e) {
        const double d = distance_to_shape(graph.shape_lonlat(EdgeIndex(e)), point, kx, ky);
        if (!best || d < best->distance_m) best = Snap{EdgeIndex(e), d};
    }
    return best;
}

EdgeLocator::EdgeLocator(const RoadGraph& graph) : m_graph(graph) {
    if (!graph.geo_referenced() || graph.num_edges() == 0) return;
    double lon1 = -1e300, lat1 = -1e300;
    m_lon0 = m_lat0 = 1e300;
    for (std::size_t e = 0; e < graph.num_edges(); ++e)
        for (auto p : graph.shape_lonlat(EdgeIndex(e))) {
            m_lon0 = std::min(m_lon0, p.lon), m_lat0 = std::min(m_lat0, p.lat);
            lon1 = std::max(lon1, p.lon), lat1 = std::max(lat1, p.lat);
        }
    const double mid_lat = (m_lat0 + lat1) / 2;
    m_cell_lat = 200 / (kEarthR * kRad);
    m_cell_lon = m_cell_lat / std::max(0.01, std::cos(mid_lat * kRad));
    m_nx = static_cast<int>((lon1 - m_lon0) / m_cell_lon) + 1;
    m_ny = static_cast<int>((lat1 - m_lat0) / m_cell_lat) + 1;
    // each edge once per cell that a box of one of its segments touches (counting sort)
    std::vector<std::pair<std::uint32_t, std::uint32_t>> entries;  // (cell, edge)
    for (std::uint32_t e = 0; e < graph.num_edges(); ++e) {
        const auto shape = graph.shape_lonlat(EdgeIndex(e));
        const auto before = entries.size();
        for (std::size_t i = 0; i + 1 < shape.size(); ++i) {
            auto cell = [&](double v, double v0, double size, int n) {
                return std::clamp(static_cast<int>((v - v0) / size), 0, n - 1);
            };
            const int x0 = cell(std::min(shape[i].lon, shape[i + 1].lon), m_lon0, m_cell_lon, m_nx);
            const int x1 = cell(std::max(shape[i].lon, shape[i + 1].lon), m_lon0, m_cell_lon, m_nx);
            const int y0 = cell(std::min(shape[i].lat, shape[i + 1].lat), m_lat0, m_cell_lat, m_ny);
            const int y1 = cell(std::max(shape[i].lat, shape[i + 1].lat), m_lat0, m_cell_lat, m_ny);
            for (int y = y0; y <= y1; ++y)
                for (int x = x0; x <= x1; ++x)
                    entries.emplace_back(static_cast<std::uint32_t>(y * m_nx + x), e);
        }
        std::sort(entries.begin() + static_cast<std::ptrdiff_t>(before), entries.end());
        entries.erase(
            std::unique(entries.begin() + static_cast<std::ptrdiff_t>(before), entries.end()),
            entries.end());
    }
    std::sort(entries.begin(), entries.end());
    m_first.assign(static_cast<std::size_t>(m_nx) * m_ny + 1, 0);
    for (const auto& [c, e] : entries) ++m_first[c + 1];
    for (std::size_t c = 0; c + 1 < m_first.size(); ++c) m_first[c + 1] += m_first[c];
    for (const auto& [c, e] : entries) m_edges.push_back(e);
}

std::optional<Snap> EdgeLocator::nearest(LonLat point, double max_m) const {
    if (m_first.empty()) return std::nullopt;
    const double kx = kEarthR * kRad * std::cos(point.lat * kRad), ky = kEarthR * kRad;
    // in the query's own projection (the one the distances use) a cell is this wide and high
    const double cell_m = std::min(m_cell_lon * kx, m_cell_lat * ky);
    const double fx = std::floor((point.lon - m_lon0) / m_cell_lon);
    const double fy = std::floor((point.lat - m_lat0) / m_cell_lat);
    // rings from the point's cell; one outside the grid starts at the grid's nearest ring
    const double gap = std::max({0.0, -fx, fx - (m_nx - 1), -fy, fy - (m_ny - 1)});
    if (gap > 1e7) return std::nullopt;
    const auto cx = static_cast<long>(fx), cy = static_cast<long>(fy);
    const long last_ring = static_cast<long>(gap) + std::max(m_nx, m_ny);
    std::optional<Snap> best;
    std::vector<std::uint32_t> seen;
    for (long r = static_cast<long>(gap); r <= last_ring; ++r) {
        // every edge not yet seen lies in cells of ring r or beyond: at least (r - 1) cells away
        const double beyond = static_cast<double>(std::max(0L, r - 1)) * cell_m;
        if (beyond > max_m || (best && best->distance_m < beyond)) break;
        for (long y = cy - r; y <= cy + r; ++y) {
            if (y < 0 || y >= m_ny) continue;
            const bool edge_row = y == cy - r || y == cy + r;
            for (long x = cx - r; x <= cx + r; x += (edge_row || r == 0) ? 1 : 2 * r) {
                if (x < 0 || x >= m_nx) continue;
                const auto c = static_cast<std::size_t>(y * m_nx + x);
                for (auto k = m_first[c]; k < m_first[c + 1]; ++k) {
                    const auto e = m_edges[k];
                    if (std::find(seen.begin(), seen.end(), e) != seen.end()) continue;
                    seen.push_back(e);
                    const double d =
                        distance_to_shape(m_graph.shape_lonlat(EdgeIndex(e)), point, kx, ky);
                    // ties to the lower edge number, as the linear scan's first strict minimum
                    if (!best || d < best->distance_m ||
                        (d == best->distance_m && e < best->edge.value()))
                        best = Snap{EdgeIndex(e), d};
                }
            }
        }
    }
    if (best && best->distance_m > max_m) return std::nullopt;
    return best;
}

}  // namespace routepref::graph
