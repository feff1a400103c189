#include "importers/map_matcher.hpp"

#include <algorithm>
#include <boost/geometry.hpp>
#include <boost/geometry/index/rtree.hpp>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <unordered_map>  // candidates per edge

namespace routepref::importers {

namespace bg = boost::geometry;
namespace bgi = boost::geometry::index;
using graph::EdgeIndex;
using Point = bg::model::point<double, 2, bg::cs::cartesian>;
using Segment = bg::model::segment<Point>;
using Value = std::pair<Segment, std::uint32_t>;  // segment and its edge

struct MapMatcher::Index {
    bgi::rtree<Value, bgi::quadratic<16>> tree;
    std::vector<std::vector<graph::XY>> shapes;  // per edge, local metres
    std::vector<double> scale;                   // edge length / shape length
    // Per transition: the straight distance from the end of one edge's shape to the start of
    // the next, i.e. across the junction. Edge lengths stop at the junction; without this a
    // route through large junctions looks shorter than the vehicle's path, and a detour that
    // adds the missing metres would fit the points better than the road taken.
    std::vector<double> junction_m;
};

namespace {
constexpr double kNegInf = -std::numeric_limits<double>::infinity();

struct Candidate {
    std::uint32_t edge;
    double offset;  // metres from the edge's start (in edge length units)
    double distance;
    graph::XY at;  // the point's projection onto the edge, local metres
};
}  // namespace

MapMatcher::MapMatcher(const graph::RoadGraph& graph, MatchOptions options)
    : m_graph(graph), m_options(options), m_index(std::make_unique<Index>()) {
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
        for (auto p : graph.shape_lonlat(EdgeIndex(e)))
            xy.push_back({(p.lon - m_lon0) * m_kx, (p.lat - m_lat0) * m_ky});
        const double len = graph::polyline_length_m(xy);
        m_index->scale.push_back(len > 0 ? graph.length_m(EdgeIndex(e)) / len : 1.0);
        for (std::size_t i = 0; i + 1 < xy.size(); ++i)
            values.emplace_back(Segment(Point(xy[i].x, xy[i].y), Point(xy[i + 1].x, xy[i + 1].y)),
                                e);
        m_index->shapes.push_back(std::move(xy));
    }
    m_index->tree = bgi::rtree<Value, bgi::quadratic<16>>(values.begin(), values.end());
    for (std::uint32_t t = 0; t < graph.num_transitions(); ++t) {
        const auto& a = m_index->shapes[graph.transition_source(graph::TransitionIndex(t)).value()];
        const auto& b = m_index->shapes[graph.transition_target(graph::TransitionIndex(t)).value()];
        m_index->junction_m.push_back(
            a.empty() || b.empty()
                ? 0.0
                : std::hypot(b.front().x - a.back().x, b.front().y - a.back().y));
    }
}

MapMatcher::~MapMatcher() = default;

MatchResult MapMatcher::match(const std::vector<graph::LonLat>& all_points,
                              const std::vector<double>& times) const {
    const auto& o = m_options;
    // Outliers first: a point that the vehicle could only have reached from the last kept
    // point faster than max_speed_mps is dropped (reported unmatched), unless the jump
    // persists for more than max_outliers points, in which case the trace moved on.
    std::vector<std::size_t> kept;  // indices into all_points
    std::vector<std::size_t> dropped;
    if (times.size() == all_points.size() && !all_points.empty()) {
        kept.push_back(0);
        std::vector<std::size_t> pending;
        for (std::size_t i = 1; i < all_points.size(); ++i) {
            const std::size_t last = kept.back();
            const double dt = times[i] - times[last];
            const double d = graph::haversine_m(all_points[last], all_points[i]);
            if (dt > 0 && d / dt > o.max_speed_mps && d > o.radius_m) {
                pending.push_back(i);
                if (pending.size() <= static_cast<std::size_t>(o.max_outliers)) continue;
                kept.insert(kept.end(), pending.begin(), pending.end());  // a real jump
            } else {
                dropped.insert(dropped.end(), pending.begin(), pending.end());
                kept.push_back(i);
            }
            pending.clear();
        }
        dropped.insert(dropped.end(), pending.begin(), pending.end());
    } else {
        for (std::size_t i = 0; i < all_points.size(); ++i) kept.push_back(i);
    }
    // Points within min_move_m of the last used one add no information about the route, only
    // chances for noise to pick a different road (Newson & Krumm drop those within 2 sigma).
    if (o.min_move_m > 0 && kept.size() > 2) {
        std::vector<std::size_t> moved = {kept.front()};
        for (std::size_t k = 1; k < kept.size(); ++k)
            if (k + 1 == kept.size() ||
                graph::haversine_m(all_points[moved.back()], all_points[kept[k]]) >= o.min_move_m)
                moved.push_back(kept[k]);
        kept = std::move(moved);
    }
    std::vector<graph::LonLat> points;
    for (auto i : kept) points.push_back(all_points[i]);
    const std::size_t n = points.size();
    std::vector<graph::XY> xy(n);
    for (std::size_t i = 0; i < n; ++i)
        xy[i] = {(points[i].lon - m_lon0) * m_kx, (points[i].lat - m_lat0) * m_ky};

    // candidates per point
    std::vector<std::vector<Candidate>> cands(n);
    for (std::size_t i = 0; i < n; ++i) {
        const Point p(xy[i].x, xy[i].y);
        std::unordered_map<std::uint32_t, Candidate> best;
        for (auto it =
                 m_index->tree.qbegin(bgi::nearest(p, static_cast<unsigned>(4 * o.max_candidates)));
             it != m_index->tree.qend(); ++it) {
            const auto& shape = m_index->shapes[it->second];
            // offset of the projection along the edge
            double along = 0, dist = std::numeric_limits<double>::infinity(), off = 0;
            graph::XY at{};
            for (std::size_t s = 0; s + 1 < shape.size(); ++s) {
                const double dx = shape[s + 1].x - shape[s].x, dy = shape[s + 1].y - shape[s].y;
                const double l2 = dx * dx + dy * dy, l = std::sqrt(l2);
                const double u =
                    l2 > 0 ? std::clamp(
                                 ((xy[i].x - shape[s].x) * dx + (xy[i].y - shape[s].y) * dy) / l2,
                                 0.0, 1.0)
                           : 0.0;
                const double d =
                    std::hypot(shape[s].x + u * dx - xy[i].x, shape[s].y + u * dy - xy[i].y);
                if (d < dist) {
                    dist = d, off = along + u * l;
                    at = {shape[s].x + u * dx, shape[s].y + u * dy};
                }
                along += l;
            }
            if (dist > o.radius_m) continue;
            auto [pos, inserted] = best.emplace(
                it->second, Candidate{it->second, off * m_index->scale[it->second], dist, at});
            if (!inserted && dist < pos->second.distance)
                pos->second = {it->second, off * m_index->scale[it->second], dist, at};
        }
        for (const auto& [e, c] : best) cands[i].push_back(c);
        std::sort(cands[i].begin(), cands[i].end(), [](const Candidate& a, const Candidate& b) {
            return a.distance < b.distance || (a.distance == b.distance && a.edge < b.edge);
        });
        if (cands[i].size() > static_cast<std::size_t>(o.max_candidates))
            cands[i].resize(static_cast<std::size_t>(o.max_candidates));
    }

    // Bounded Dijkstra over edges from a candidate's edge: dist[a] = metres from the end of
    // `from` to the end of a, with parents. Dense arrays reset through the touched list; the
    // search stops once every edge in `goals` is settled.
    const auto first_out = m_graph.first_out();
    const auto targets = m_graph.transition_targets();
    constexpr double kInf = std::numeric_limits<double>::infinity();
    std::vector<double> dist(m_graph.num_edges(), kInf);
    std::vector<std::uint32_t> parent(m_graph.num_edges());
    std::vector<std::uint32_t> touched;
    using Item = std::pair<double, std::uint32_t>;
    std::vector<Item> heap;
    std::vector<std::uint32_t> goals;
    auto step = [&](std::uint32_t t) {  // a U-turn counts as extra distance
        return m_graph.length_m(EdgeIndex(targets[t])) + m_index->junction_m[t] +
               (m_graph.turn(graph::TransitionIndex(t)) == graph::TurnClass::uturn
                    ? o.uturn_penalty_m
                    : 0.0);
    };
    auto search = [&](std::uint32_t from, double bound) {
        for (auto e : touched) dist[e] = kInf;
        touched.clear();
        heap.clear();
        auto relax = [&](std::uint32_t a, double d, std::uint32_t p) {
            if (d >= dist[a]) return;
            if (dist[a] == kInf) touched.push_back(a);
            dist[a] = d, parent[a] = p;
            heap.emplace_back(d, a);
            std::push_heap(heap.begin(), heap.end(), std::greater<>());
        };
        for (auto t = first_out[from]; t < first_out[from + 1]; ++t)
            relax(targets[t], step(t), from);
        std::size_t open_goals = goals.size();
        while (!heap.empty() && open_goals > 0) {
            std::pop_heap(heap.begin(), heap.end(), std::greater<>());
            const auto [d, e] = heap.back();
            heap.pop_back();
            if (d > dist[e]) continue;
            if (d > bound) break;
            open_goals -= static_cast<std::size_t>(std::count(goals.begin(), goals.end(), e));
            for (auto t = first_out[e]; t < first_out[e + 1]; ++t)
                relax(targets[t], d + step(t), e);
        }
    };
    // b on a's edge, ahead of a or behind it by no more than noise: the vehicle stayed on the
    // edge (a stopped car's fixes scatter backwards too; that is no loop around the block)
    auto stays = [&](const Candidate& a, const Candidate& b) {
        return a.edge == b.edge && b.offset >= a.offset - 2 * o.sigma_m;
    };
    // route distance from candidate a to candidate b (infinity when unreachable)
    auto route_distance = [&](const Candidate& a, const Candidate& b) {
        if (stays(a, b)) return std::max(0.0, b.offset - a.offset);
        if (dist[b.edge] == kInf) return kInf;
        return (m_graph.length_m(EdgeIndex(a.edge)) - a.offset) + dist[b.edge] -
               m_graph.length_m(EdgeIndex(b.edge)) + b.offset;
    };
    auto emission = [&](const Candidate& c) {
        return -0.5 * (c.distance / o.sigma_m) * (c.distance / o.sigma_m);
    };

    MatchResult result;
    std::vector<std::vector<double>> score(n);
    std::vector<std::vector<int>> back(n);
    // trans[t][i * |cands[t]| + j]: log transition from candidate i of t-1 to j of t
    std::vector<std::vector<double>> trans(n);
    std::size_t span_start = n;  // first point of the open span
    // Forward-backward over the span: the posterior probability of each chosen candidate.
    auto confidence = [&](std::size_t last, const std::vector<int>& chosen) {
        auto lse = [](const std::vector<double>& v) {
            const double m = *std::max_element(v.begin(), v.end());
            if (m == kNegInf) return kNegInf;
            double s = 0;
            for (double x : v) s += std::exp(x - m);
            return m + std::log(s);
        };
        const std::size_t len = last - span_start + 1;
        std::vector<std::vector<double>> alpha(len), beta(len);
        std::vector<double> terms;
        for (std::size_t k = 0; k < len; ++k) {
            const std::size_t t = span_start + k;
            alpha[k].resize(cands[t].size());
            for (std::size_t j = 0; j < cands[t].size(); ++j) {
                double a = 0;
                if (k > 0) {
                    terms.clear();
                    for (std::size_t i = 0; i < cands[t - 1].size(); ++i)
                        terms.push_back(alpha[k - 1][i] + trans[t][i * cands[t].size() + j]);
                    a = lse(terms);
                }
                alpha[k][j] = a + emission(cands[t][j]);
            }
        }
        beta[len - 1].assign(cands[last].size(), 0.0);
        for (std::size_t k = len - 1; k-- > 0;) {
            const std::size_t t = span_start + k;
            beta[k].resize(cands[t].size());
            for (std::size_t i = 0; i < cands[t].size(); ++i) {
                terms.clear();
                for (std::size_t j = 0; j < cands[t + 1].size(); ++j)
                    terms.push_back(trans[t + 1][i * cands[t + 1].size() + j] +
                                    emission(cands[t + 1][j]) + beta[k + 1][j]);
                beta[k][i] = lse(terms);
            }
        }
        const double log_z = lse(alpha[len - 1]);
        double sum = 0;
        for (std::size_t k = 0; k < len; ++k)
            sum += std::exp(alpha[k][chosen[k]] + beta[k][chosen[k]] - log_z);
        return sum / static_cast<double>(len);
    };
    auto close_span = [&](std::size_t last) {
        if (span_start >= n || last < span_start) return;
        // backtrack the best candidate chain
        std::vector<int> chosen(last - span_start + 1);
        chosen.back() = static_cast<int>(std::max_element(score[last].begin(), score[last].end()) -
                                         score[last].begin());
        for (std::size_t t = last; t > span_start; --t)
            chosen[t - 1 - span_start] = back[t][chosen[t - span_start]];
        MatchedSpan span;
        span.first_point = span_start;
        span.last_point = last;
        span.edges.push_back(EdgeIndex(cands[span_start][chosen[0]].edge));
        span.points.push_back({span_start, 0, cands[span_start][chosen[0]].offset});
        // A path back onto one of its edges within max_loop_m (a lap of a mini-roundabout, out
        // and back on a stub) is how the HMM explains a slow or stopped car's scattered fixes,
        // not a route: the loop is cut out and its points stay where the vehicle was on that
        // edge.
        auto append = [&](EdgeIndex e) {
            double loop = 0;
            for (std::size_t k = span.edges.size(); k-- > 0 && loop <= o.max_loop_m;) {
                if (span.edges[k] != e) {
                    loop += m_graph.length_m(span.edges[k]);
                    continue;
                }
                span.edges.resize(k + 1);
                double held = m_graph.length_m(e);  // the loop left the edge at its end
                for (const auto& p : span.points)
                    if (p.edge_pos == k) held = p.offset_m;
                for (auto& p : span.points)
                    if (p.edge_pos > k) p.edge_pos = k, p.offset_m = held;
                return;
            }
            span.edges.push_back(e);
        };
        for (std::size_t t = span_start + 1; t <= last; ++t) {
            const auto& a = cands[t - 1][chosen[t - 1 - span_start]];
            const auto& b = cands[t][chosen[t - span_start]];
            if (stays(a, b)) {
                span.points.push_back({t, span.edges.size() - 1, b.offset});
                continue;
            }
            const double gc = std::hypot(xy[t].x - xy[t - 1].x, xy[t].y - xy[t - 1].y);
            goals.assign(1, b.edge);
            search(a.edge, o.route_factor * gc + o.route_slack_m);  // the bound Viterbi used
            std::vector<EdgeIndex> path;
            for (std::uint32_t e = b.edge; e != a.edge || path.empty();) {
                path.push_back(EdgeIndex(e));
                e = parent[e];
                if (e == a.edge) break;
            }
            for (auto e = path.rbegin(); e != path.rend(); ++e) append(*e);
            span.points.push_back({t, span.edges.size() - 1, b.offset});
        }
        span.confidence = confidence(last, chosen);
        result.spans.push_back(std::move(span));
        span_start = n;
    };

    for (std::size_t t = 0; t < n; ++t) {
        if (cands[t].empty()) {
            close_span(t == 0 ? 0 : t - 1);
            result.unmatched.push_back(t);
            continue;
        }
        score[t].assign(cands[t].size(), kNegInf);
        back[t].assign(cands[t].size(), -1);
        if (span_start < n) {
            const double gc = std::hypot(xy[t].x - xy[t - 1].x, xy[t].y - xy[t - 1].y);
            const double bound = o.route_factor * gc + o.route_slack_m;
            trans[t].assign(cands[t - 1].size() * cands[t].size(), kNegInf);
            goals.clear();
            for (const auto& c : cands[t]) goals.push_back(c.edge);
            for (std::size_t i = 0; i < cands[t - 1].size(); ++i) {
                if (score[t - 1][i] == kNegInf) continue;
                search(cands[t - 1][i].edge, bound);
                for (std::size_t j = 0; j < cands[t].size(); ++j) {
                    const double rd = route_distance(cands[t - 1][i], cands[t][j]);
                    if (!(rd <= bound)) continue;
                    // against the distance between the candidates, not the fixes: the fixes
                    // of a stopped car lie metres apart, which a lap of a mini-roundabout
                    // would explain better than standing still
                    const auto &p = cands[t - 1][i].at, &q = cands[t][j].at;
                    const double log_trans =
                        -std::abs(rd - std::hypot(q.x - p.x, q.y - p.y)) / o.beta_m;
                    trans[t][i * cands[t].size() + j] = log_trans;
                    const double s = score[t - 1][i] + log_trans;
                    if (s > score[t][j]) score[t][j] = s, back[t][j] = static_cast<int>(i);
                }
            }
            bool any = false;
            for (std::size_t j = 0; j < cands[t].size(); ++j)
                if (score[t][j] > kNegInf) score[t][j] += emission(cands[t][j]), any = true;
            if (any) continue;
            close_span(t - 1);  // no route from the previous point: split here
            ++result.breaks;
            score[t].assign(cands[t].size(), kNegInf);
        }
        span_start = t;
        for (std::size_t j = 0; j < cands[t].size(); ++j) score[t][j] = emission(cands[t][j]);
    }
    close_span(n - 1);
    // back to the caller's point numbers
    for (auto& span : result.spans) {
        span.first_point = kept[span.first_point], span.last_point = kept[span.last_point];
        for (auto& p : span.points) p.point = kept[p.point];
    }
    for (auto& u : result.unmatched) u = kept[u];
    result.unmatched.insert(result.unmatched.end(), dropped.begin(), dropped.end());
    std::sort(result.unmatched.begin(), result.unmatched.end());
    result.outliers = dropped.size();
    return result;
}

std::vector<TimedEdge> edge_times(const graph::RoadGraph& graph, const MatchedSpan& span,
                                  const std::vector<double>& times) {
    std::vector<TimedEdge> out;
    if (span.edges.empty() || span.points.empty()) return out;
    std::vector<double> start(span.edges.size() + 1, 0.0);  // path distance at each edge start
    for (std::size_t i = 0; i < span.edges.size(); ++i)
        start[i + 1] = start[i] + graph.length_m(span.edges[i]);
    // the points' distances along the path, made non-decreasing against rounding
    std::vector<double> at, t;
    for (const auto& p : span.points) {
        const double d = start[p.edge_pos] + p.offset_m;
        at.push_back(at.empty() ? d : std::max(d, at.back()));
        t.push_back(times.at(p.point));
    }
    auto time_at = [&](double d) {
        if (d <= at.front()) return t.front();
        if (d >= at.back()) return t.back();
        const auto k =
            static_cast<std::size_t>(std::upper_bound(at.begin(), at.end(), d) - at.begin()) - 1;
        const double span_d = at[k + 1] - at[k];
        return span_d > 0 ? t[k] + (d - at[k]) / span_d * (t[k + 1] - t[k]) : t[k];
    };
    for (std::size_t i = 0; i < span.edges.size(); ++i)
        out.push_back({span.edges[i], i == 0 ? t.front() : time_at(start[i]),
                       i + 1 == span.edges.size() ? t.back() : time_at(start[i + 1])});
    return out;
}

}  // namespace routepref::importers
