#include "matching/candidates.hpp"

#include <algorithm>
#include <boost/geometry.hpp>
#include <boost/geometry/index/rtree.hpp>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace routepref::matching {

namespace bg = boost::geometry;
namespace bgi = boost::geometry::index;
using graph::EdgeIndex;
using Point = bg::model::point<double, 2, bg::cs::cartesian>;
using Segment = bg::model::segment<Point>;
using Value = std::pair<Segment, std::uint32_t>;  // segment and its edge

struct CandidateIndex::Tree {
    bgi::rtree<Value, bgi::quadratic<16>> rtree;
};

CandidateIndex::CandidateIndex(const graph::RoadGraph& graph) : m_tree(std::make_unique<Tree>()) {
    if (!graph.geo_referenced())
        throw std::invalid_argument("map matching needs a geo-referenced network");
    double n = 0;
    for (std::uint32_t e = 0; e < graph.num_edges(); ++e)
        for (auto p : graph.shape_lonlat(EdgeIndex(e))) m_lon0 += p.lon, m_lat0 += p.lat, ++n;
    m_lon0 /= std::max(n, 1.0), m_lat0 /= std::max(n, 1.0);
    m_kx = 6371008.8 * std::numbers::pi / 180 * std::cos(m_lat0 * std::numbers::pi / 180);
    m_ky = 6371008.8 * std::numbers::pi / 180;
    std::vector<Value> values;
    for (std::uint32_t e = 0; e < graph.num_edges(); ++e) {
        std::vector<graph::XY> xy;
        for (auto p : graph.shape_lonlat(EdgeIndex(e))) xy.push_back(to_local(p));
        const double len = graph::polyline_length_m(xy);
        m_scale.push_back(len > 0 ? graph.length_m(EdgeIndex(e)) / len : 1.0);
        for (std::size_t i = 0; i + 1 < xy.size(); ++i)
            values.emplace_back(Segment(Point(xy[i].x, xy[i].y), Point(xy[i + 1].x, xy[i + 1].y)),
                                e);
        m_shapes.push_back(std::move(xy));
    }
    m_tree->rtree = bgi::rtree<Value, bgi::quadratic<16>>(values.begin(), values.end());
    build_area();
    for (std::uint32_t t = 0; t < graph.num_transitions(); ++t) {
        const auto& a = m_shapes[graph.transition_source(graph::TransitionIndex(t)).value()];
        const auto& b = m_shapes[graph.transition_target(graph::TransitionIndex(t)).value()];
        m_junction_m.push_back(a.empty() || b.empty() ? 0.0
                                                      : std::hypot(b.front().x - a.back().x,
                                                                   b.front().y - a.back().y));
    }
}

CandidateIndex::~CandidateIndex() = default;

void CandidateIndex::build_area() {
    double x0 = std::numeric_limits<double>::infinity(), y0 = x0, x1 = -x0, y1 = -x0;
    for (const auto& shape : m_shapes)
        for (const auto& p : shape)
            x0 = std::min(x0, p.x), y0 = std::min(y0, p.y), x1 = std::max(x1, p.x),
            y1 = std::max(y1, p.y);
    if (!(x0 <= x1)) return;  // no shapes: nothing is inside
    constexpr double c = kAreaCell_m;
    // two cells of margin: one for the roads' neighbourhood, one for the outside to flood from
    m_area_x0 = x0 - 2 * c, m_area_y0 = y0 - 2 * c;
    m_area_nx = static_cast<int>((x1 - m_area_x0) / c) + 3;
    m_area_ny = static_cast<int>((y1 - m_area_y0) / c) + 3;
    const auto cells = static_cast<std::size_t>(m_area_nx) * static_cast<std::size_t>(m_area_ny);
    auto at = [&](int i, int j) { return static_cast<std::size_t>(j) * m_area_nx + i; };
    std::vector<bool> road(cells, false);  // within one cell of a road
    for (const auto& shape : m_shapes)
        for (std::size_t s = 0; s + 1 < shape.size(); ++s) {
            const double len = std::hypot(shape[s + 1].x - shape[s].x, shape[s + 1].y - shape[s].y);
            const int steps = static_cast<int>(len / (c / 2)) + 1;
            for (int k = 0; k <= steps; ++k) {
                const double u = static_cast<double>(k) / steps;
                const int i = static_cast<int>(
                    (shape[s].x + u * (shape[s + 1].x - shape[s].x) - m_area_x0) / c);
                const int j = static_cast<int>(
                    (shape[s].y + u * (shape[s + 1].y - shape[s].y) - m_area_y0) / c);
                for (int di = -1; di <= 1; ++di)
                    for (int dj = -1; dj <= 1; ++dj) road[at(i + di, j + dj)] = true;
            }
        }
    // flood the outside from the grid's border through cells without a road
    std::vector<bool> outside(cells, false);
    std::vector<std::pair<int, int>> stack = {{0, 0}};
    outside[at(0, 0)] = true;
    while (!stack.empty()) {
        const auto [i, j] = stack.back();
        stack.pop_back();
        const std::pair<int, int> next[] = {{i + 1, j}, {i - 1, j}, {i, j + 1}, {i, j - 1}};
        for (const auto& [a, b] : next) {
            if (a < 0 || b < 0 || a >= m_area_nx || b >= m_area_ny) continue;
            if (road[at(a, b)] || outside[at(a, b)]) continue;
            outside[at(a, b)] = true;
            stack.emplace_back(a, b);
        }
    }
    m_area.resize(cells);
    for (std::size_t k = 0; k < cells; ++k) m_area[k] = !outside[k];
}

bool CandidateIndex::inside_area(graph::XY p) const {
    const double fi = std::floor((p.x - m_area_x0) / kAreaCell_m);
    const double fj = std::floor((p.y - m_area_y0) / kAreaCell_m);
    if (!(fi >= 0 && fj >= 0 && fi < m_area_nx && fj < m_area_ny)) return false;
    return m_area[static_cast<std::size_t>(fj) * m_area_nx + static_cast<std::size_t>(fi)];
}

graph::XY CandidateIndex::to_local(graph::LonLat p) const {
    return {(p.lon - m_lon0) * m_kx, (p.lat - m_lat0) * m_ky};
}

std::vector<Candidate> CandidateIndex::near(graph::XY xy, double radius_m,
                                            int max_candidates) const {
    // every edge with a segment whose box meets the radius's box: a k-nearest-segments query
    // misses roads where a few curved edges with many short segments crowd the nearest ones
    const bg::model::box<Point> box(Point(xy.x - radius_m, xy.y - radius_m),
                                    Point(xy.x + radius_m, xy.y + radius_m));
    std::vector<std::uint32_t> edges;
    for (auto it = m_tree->rtree.qbegin(bgi::intersects(box)); it != m_tree->rtree.qend(); ++it)
        edges.push_back(it->second);
    std::sort(edges.begin(), edges.end());
    edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
    std::vector<Candidate> out;
    for (const auto e : edges) {
        const auto& shape = m_shapes[e];
        // the nearest projection onto the edge's segments, and its offset along the edge
        double along = 0, dist = std::numeric_limits<double>::infinity(), off = 0;
        graph::XY at{};
        for (std::size_t s = 0; s + 1 < shape.size(); ++s) {
            const double dx = shape[s + 1].x - shape[s].x, dy = shape[s + 1].y - shape[s].y;
            const double l2 = dx * dx + dy * dy, l = std::sqrt(l2);
            const double u =
                l2 > 0 ? std::clamp(((xy.x - shape[s].x) * dx + (xy.y - shape[s].y) * dy) / l2, 0.0,
                                    1.0)
                       : 0.0;
            const double d = std::hypot(shape[s].x + u * dx - xy.x, shape[s].y + u * dy - xy.y);
            if (d < dist) {
                dist = d, off = along + u * l;
                at = {shape[s].x + u * dx, shape[s].y + u * dy};
            }
            along += l;
        }
        if (dist <= radius_m) out.push_back({EdgeIndex(e), off * m_scale[e], dist, at});
    }
    std::sort(out.begin(), out.end(), [](const Candidate& a, const Candidate& b) {
        return a.distance < b.distance || (a.distance == b.distance && a.edge < b.edge);
    });
    if (out.size() > static_cast<std::size_t>(max_candidates))
        out.resize(static_cast<std::size_t>(max_candidates));
    return out;
}

}  // namespace routepref::matching
