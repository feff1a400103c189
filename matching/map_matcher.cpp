#include "matching/map_matcher.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "graph/edge_search.hpp"
#include "matching/hmm.hpp"

namespace routepref::matching {

using graph::EdgeIndex;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The metres of moving along transition t onto edge a: the edge, the junction crossed, and a
// penalty for a U-turn.
struct StepCost {
    const graph::RoadGraph& graph;
    const CandidateIndex& index;
    double uturn_penalty_m;
    double operator()(std::uint32_t t, std::uint32_t a) const {
        return graph.length_m(EdgeIndex(a)) + index.junction_m(t) +
               (graph.turn(graph::TransitionIndex(t)) == graph::TurnClass::uturn ? uturn_penalty_m
                                                                                 : 0.0);
    }
};

}  // namespace

// One match() call: the used points in local metres, their times, their candidates, and the
// search state shared by all route distances.
struct MapMatcher::Trace {
    std::vector<graph::XY> xy;
    std::vector<double> t;
    std::vector<std::vector<Candidate>> cands;
    graph::EdgeSearch search;
    StepCost cost;
    // b on a's edge, ahead of a or behind it by no more than noise: the vehicle stayed on the
    // edge (a stopped car's fixes scatter backwards too; that is no loop around the block)
    bool stays(const Candidate& a, const Candidate& b, double sigma_m) const {
        return a.edge == b.edge && b.offset >= a.offset - 2 * sigma_m;
    }
    // The first search bound between used points p and q: a detour of route_factor over the
    // straight line. Most steps are found within it, and it keeps each search small.
    double bound(std::size_t p, std::size_t q, const MatchOptions& o) const {
        const double gc = std::hypot(xy[q].x - xy[p].x, xy[q].y - xy[p].y);
        return o.route_factor * gc + o.route_slack_m;
    }
    // The widest bound: as far as the vehicle can drive in the time between the fixes at
    // max_route_speed_mps, plus both fixes' search radius. Fixes 15 s apart leave room for a
    // block's detour that no multiple of the straight line allows; the first bound where the
    // fixes carry no times.
    double wide_bound(std::size_t p, std::size_t q, const MatchOptions& o) const {
        const double dt = t[q] - t[p];
        return std::max(bound(p, q, o), dt > 0 ? o.max_route_speed_mps * dt + 2 * o.radius_m : 0.0);
    }
};

MapMatcher::MapMatcher(const graph::RoadGraph& graph, MatchOptions options)
    : m_graph(graph), m_options(options), m_index(graph) {}

MapMatcher::~MapMatcher() = default;

void MapMatcher::select_points(std::span<const graph::GpsPoint> points,
                               std::vector<std::size_t>& kept,
                               std::vector<std::size_t>& dropped) const {
    const auto& o = m_options;
    // Outliers first: a point that the vehicle could only have reached from the last kept
    // point faster than max_speed_mps is dropped (reported unmatched), unless the jump
    // persists for more than max_outliers points, in which case the trace moved on.
    if (!points.empty()) kept.push_back(0);
    std::vector<std::size_t> pending;
    for (std::size_t i = 1; i < points.size(); ++i) {
        const std::size_t last = kept.back();
        const double dt = points[i].t - points[last].t;
        const double d = graph::haversine_m(points[last].position(), points[i].position());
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
    // Points within min_move_m of the last used one add no information about the route, only
    // chances for noise to pick a different road (Newson & Krumm drop those within 2 sigma).
    if (o.min_move_m > 0 && kept.size() > 2) {
        std::vector<std::size_t> moved = {kept.front()};
        for (std::size_t k = 1; k < kept.size(); ++k)
            if (k + 1 == kept.size() ||
                graph::haversine_m(points[moved.back()].position(), points[kept[k]].position()) >=
                    o.min_move_m)
                moved.push_back(kept[k]);
        kept = std::move(moved);
    }
}

MatchedSpan MapMatcher::trace_path(Trace& tr, const OpenSpan& open,
                                   const std::vector<std::size_t>& chosen) const {
    const auto& o = m_options;
    const auto& steps = open.steps;
    MatchedSpan span;
    span.first_point = steps.front();
    span.last_point = steps.back();
    span.edges.push_back(tr.cands[steps[0]][chosen[0]].edge);
    span.points.push_back({steps[0], 0, tr.cands[steps[0]][chosen[0]].offset});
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
    for (std::size_t k = 1; k < steps.size(); ++k) {
        const auto& a = tr.cands[steps[k - 1]][chosen[k - 1]];
        const auto& b = tr.cands[steps[k]][chosen[k]];
        if (tr.stays(a, b, o.sigma_m)) {
            span.points.push_back({steps[k], span.edges.size() - 1, b.offset});
            continue;
        }
        const EdgeIndex goal[] = {b.edge};
        // the bound the Viterbi step used, so that the path is the one it scored
        graph::search_to_goals(tr.search, a.edge, tr.cost, open.bounds[k], goal);
        std::vector<EdgeIndex> path;
        for (EdgeIndex e = b.edge; e != a.edge || path.empty();) {
            path.push_back(e);
            e = tr.search.parent(e);
            if (e == a.edge) break;
        }
        for (auto e = path.rbegin(); e != path.rend(); ++e) append(*e);
        span.points.push_back({steps[k], span.edges.size() - 1, b.offset});
    }
    return span;
}

MatchResult MapMatcher::match(std::span<const graph::GpsPoint> all_points) const {
    const auto& o = m_options;
    std::vector<std::size_t> kept, dropped;  // indices into all_points
    select_points(all_points, kept, dropped);
    const std::size_t n = kept.size();
    Trace tr{{}, {}, {}, graph::EdgeSearch(m_graph), StepCost{m_graph, m_index, o.uturn_penalty_m}};
    std::vector<bool> inside;
    for (auto i : kept) {
        tr.xy.push_back(m_index.to_local(all_points[i].position()));
        tr.t.push_back(all_points[i].t);
        inside.push_back(m_index.inside_area(tr.xy.back()));
        tr.cands.push_back(inside.back() ? m_index.near(tr.xy.back(), o.radius_m, o.max_candidates)
                                         : std::vector<Candidate>{});
    }
    // route distance from candidate a to candidate b after a search from a's edge
    auto route_distance = [&](const Candidate& a, const Candidate& b) {
        if (tr.stays(a, b, o.sigma_m)) return std::max(0.0, b.offset - a.offset);
        if (tr.search.distance(b.edge) == kInf) return kInf;
        return (m_graph.length_m(a.edge) - a.offset) + tr.search.distance(b.edge) -
               m_graph.length_m(b.edge) + b.offset;
    };

    MatchResult result;
    std::optional<Lattice> lattice;  // of the open span
    OpenSpan open;                   // its steps (used point numbers) and their bounds
    auto close_span = [&] {
        if (!lattice) return;
        const auto chosen = lattice->best_path();
        auto span = trace_path(tr, open, chosen);
        span.confidence = lattice->mean_posterior(chosen);
        result.spans.push_back(std::move(span));
        lattice.reset();
        open = {};
    };
    std::vector<double> emission;
    std::vector<EdgeIndex> goals;
    // Adds step t to the open lattice with transitions from its last step found within
    // `bound`; false (and the step removed) when no candidate of t is reached.
    auto try_step = [&](std::size_t t, double bound) {
        const std::size_t prev_t = open.steps.back();
        const auto& before = tr.cands[prev_t];
        const auto& cands = tr.cands[t];
        const std::size_t prev = lattice->steps() - 1;
        lattice->add_step(emission);
        goals.clear();
        for (const auto& c : cands) goals.push_back(c.edge);
        for (std::size_t i = 0; i < before.size(); ++i) {
            if (!lattice->reachable(prev, i)) continue;
            graph::search_to_goals(tr.search, before[i].edge, tr.cost, bound, goals);
            for (std::size_t j = 0; j < cands.size(); ++j) {
                const double rd = route_distance(before[i], cands[j]);
                if (!(rd <= bound)) continue;
                // against the distance between the candidates, not the fixes: the fixes
                // of a stopped car lie metres apart, which a lap of a mini-roundabout
                // would explain better than standing still
                const auto &p = before[i].at, &q = cands[j].at;
                lattice->transition(i, j) =
                    -std::abs(rd - std::hypot(q.x - p.x, q.y - p.y)) / o.beta_m;
            }
        }
        if (!lattice->advance()) return false;
        open.steps.push_back(t);
        open.bounds.push_back(bound);
        return true;
    };
    auto set_emission = [&](std::size_t t) {
        emission.clear();
        for (const auto& c : tr.cands[t])
            emission.push_back(-0.5 * (c.distance / o.sigma_m) * (c.distance / o.sigma_m));
    };
    // Step t from the span's last step: within the first bound, else within the wide one.
    auto connect = [&](std::size_t t) {
        const std::size_t p = open.steps.back();
        const double first = tr.bound(p, t, o), wide = tr.wide_bound(p, t, o);
        return try_step(t, first) || (wide > first && try_step(t, wide));
    };
    std::vector<std::size_t> skipped;  // used points no route reached, their neighbours joined
    for (std::size_t t = 0; t < n; ++t) {
        if (!inside[t]) {  // beyond the map: the trip is clipped here
            close_span();
            result.outside.push_back(t);
            continue;
        }
        const auto& cands = tr.cands[t];
        if (cands.empty()) {
            // inside the map but near no road (a car park, a fix off by more than the
            // radius): skipped, and the span goes on from the point before it
            result.unmatched.push_back(t);
            continue;
        }
        set_emission(t);
        if (lattice) {
            if (connect(t)) continue;
            // No route from the span's last fix at a plausible speed. A fix the outlier test
            // let through (an along-track error on a viaduct, a jump to the parallel road) is
            // skipped when one of the next max_outliers fixes connects instead; otherwise the
            // trace breaks here.
            std::size_t next = t + 1;
            std::size_t limit = std::min(n, t + 1 + static_cast<std::size_t>(o.max_outliers));
            for (; next < limit && inside[next]; ++next) {
                if (tr.cands[next].empty()) continue;
                set_emission(next);
                if (connect(next)) break;
            }
            if (next < limit && inside[next]) {
                for (std::size_t k = t; k < next; ++k)
                    (tr.cands[k].empty() ? result.unmatched : skipped).push_back(k);
                t = next;
                continue;
            }
            set_emission(t);
            close_span();
            ++result.breaks;
        }
        lattice.emplace(emission);
        open.steps = {t};
        open.bounds = {0.0};
    }
    close_span();
    // back to the caller's point numbers
    for (auto& span : result.spans) {
        span.first_point = kept[span.first_point], span.last_point = kept[span.last_point];
        for (auto& p : span.points) p.point = kept[p.point];
    }
    for (auto& u : result.unmatched) u = kept[u];
    for (auto& u : result.outside) u = kept[u];
    for (auto u : skipped) result.unmatched.push_back(kept[u]);
    result.unmatched.insert(result.unmatched.end(), dropped.begin(), dropped.end());
    std::sort(result.unmatched.begin(), result.unmatched.end());
    result.outliers = dropped.size() + skipped.size();
    return result;
}

std::vector<TimedEdge> edge_times(const graph::RoadGraph& graph, const MatchedSpan& span,
                                  std::span<const graph::GpsPoint> points) {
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
        t.push_back(points[p.point].t);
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

}  // namespace routepref::matching
