#include "graph/shortest_path.hpp"

#include <algorithm>
#include <boost/graph/adjacency_list.hpp>
#include <boost/graph/strong_components.hpp>
#include <cmath>
#include <limits>
#include <numbers>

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

Heuristic straight_line_heuristic(const RoadGraph& graph, EdgeIndex to, double cost_per_metre) {
    const XY goal = graph.shape_xy(to).front();
    return [&graph, goal, cost_per_metre](EdgeIndex e) {
        const XY p = graph.shape_xy(e).back();
        return cost_per_metre * std::hypot(p.x - goal.x, p.y - goal.y);
    };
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

std::optional<Snap> nearest_edge(const RoadGraph& graph, LonLat point) {
    if (!graph.geo_referenced()) return std::nullopt;
    // Local equirectangular metres around the query point: exact enough for snapping.
    constexpr double kRad = std::numbers::pi / 180.0, kR = 6371008.8;
    const double kx = kR * kRad * std::cos(point.lat * kRad), ky = kR * kRad;
    std::optional<Snap> best;
    for (std::size_t e = 0; e < graph.num_edges(); ++e) {
        const auto shape = graph.shape_lonlat(EdgeIndex(e));
        for (std::size_t i = 0; i + 1 < shape.size(); ++i) {
            const double ax = (shape[i].lon - point.lon) * kx, ay = (shape[i].lat - point.lat) * ky;
            const double bx = (shape[i + 1].lon - point.lon) * kx,
                         by = (shape[i + 1].lat - point.lat) * ky;
            const double dx = bx - ax, dy = by - ay, len2 = dx * dx + dy * dy;
            const double s = len2 > 0 ? std::clamp(-(ax * dx + ay * dy) / len2, 0.0, 1.0) : 0.0;
            const double d = std::hypot(ax + s * dx, ay + s * dy);
            if (!best || d < best->distance_m) best = Snap{EdgeIndex(e), d};
        }
    }
    return best;
}

}  // namespace routepref::graph
