#include "matching/candidates.hpp"

#include <algorithm>
#include <boost/geometry.hpp>
#include <boost/geometry/index/rtree.hpp>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <unordered_map>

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
    for (std::uint32_t t = 0; t < graph.num_transitions(); ++t) {
        const auto& a = m_shapes[graph.transition_source(graph::TransitionIndex(t)).value()];
        const auto& b = m_shapes[graph.transition_target(graph::TransitionIndex(t)).value()];
        m_junction_m.push_back(a.empty() || b.empty() ? 0.0
                                                      : std::hypot(b.front().x - a.back().x,
                                                                   b.front().y - a.back().y));
    }
}

CandidateIndex::~CandidateIndex() = default;

graph::XY CandidateIndex::to_local(graph::LonLat p) const {
    return {(p.lon - m_lon0) * m_kx, (p.lat - m_lat0) * m_ky};
}

std::vector<Candidate> CandidateIndex::near(graph::XY xy, double radius_m,
                                            int max_candidates) const {
    const Point p(xy.x, xy.y);
    std::unordered_map<std::uint32_t, Candidate> best;
    for (auto it = m_tree->rtree.qbegin(bgi::nearest(p, static_cast<unsigned>(4 * max_candidates)));
         it != m_tree->rtree.qend(); ++it) {
        const auto& shape = m_shapes[it->second];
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
        if (dist > radius_m) continue;
        const Candidate c{EdgeIndex(it->second), off * m_scale[it->second], dist, at};
        auto [pos, inserted] = best.emplace(it->second, c);
        if (!inserted && dist < pos->second.distance) pos->second = c;
    }
    std::vector<Candidate> out;
    for (const auto& [e, c] : best) out.push_back(c);
    std::sort(out.begin(), out.end(), [](const Candidate& a, const Candidate& b) {
        return a.distance < b.distance || (a.distance == b.distance && a.edge < b.edge);
    });
    if (out.size() > static_cast<std::size_t>(max_candidates))
        out.resize(static_cast<std::size_t>(max_candidates));
    return out;
}

}  // namespace routepref::matching
