#include "graph/road_graph.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <numeric>
#include <sstream>
#include <stdexcept>

namespace routepref::graph {

std::optional<EdgeIndex> RoadGraph::find_edge(std::string_view id) const {
    auto it = m_index_of.find(std::string(id));
    if (it == m_index_of.end()) return std::nullopt;
    return EdgeIndex(it->second);
}

std::span<const XY> RoadGraph::shape_xy(EdgeIndex e) const {
    const auto b = m_first_shape[e.value()], end = m_first_shape[e.value() + 1];
    return {m_shape_xy.data() + b, end - b};
}

std::span<const LonLat> RoadGraph::shape_lonlat(EdgeIndex e) const {
    if (!m_geo) return {};
    const auto b = m_first_shape[e.value()], end = m_first_shape[e.value() + 1];
    return {m_shape_lonlat.data() + b, end - b};
}

std::optional<TransitionIndex> RoadGraph::find_transition(EdgeIndex from, EdgeIndex to) const {
    for (auto t = m_first_out[from.value()]; t < m_first_out[from.value() + 1]; ++t)
        if (m_transition_target[t] == to.value()) return TransitionIndex(t);
    return std::nullopt;
}

EdgeIndex RoadGraphBuilder::add_edge(EdgeSpec spec) {
    const auto index = static_cast<std::uint32_t>(m_edges.size());
    if (!m_index_of.emplace(spec.id, index).second)
        throw std::invalid_argument("duplicate edge id '" + spec.id + "'");
    m_edges.push_back(std::move(spec));
    return EdgeIndex(index);
}

void RoadGraphBuilder::add_transition(EdgeIndex from, EdgeIndex to, TurnClass turn,
                                      std::optional<double> turn_angle_deg) {
    m_transitions.push_back({from.value(), to.value(), turn, turn_angle_deg});
}

std::optional<EdgeIndex> RoadGraphBuilder::find_edge(std::string_view id) const {
    auto it = m_index_of.find(std::string(id));
    if (it == m_index_of.end()) return std::nullopt;
    return EdgeIndex(it->second);
}

RoadGraph RoadGraphBuilder::build() && {
    RoadGraph g;
    const std::size_t n = m_edges.size();
    g.m_geo = n > 0 && std::all_of(m_edges.begin(), m_edges.end(), [](const EdgeSpec& e) {
                  return !e.shape_lonlat.empty() && e.shape_lonlat.size() == e.shape_xy.size();
              });
    std::unordered_map<std::string, std::uint32_t> junction_of;
    auto junction = [&](const std::string& id) {
        auto [it, inserted] =
            junction_of.emplace(id, static_cast<std::uint32_t>(g.m_junction_ids.size()));
        if (inserted) g.m_junction_ids.push_back(id);
        return JunctionIndex(it->second);
    };
    g.m_first_shape.push_back(0);
    for (auto& e : m_edges) {
        g.m_from.push_back(junction(e.from_junction));
        g.m_to.push_back(junction(e.to_junction));
        g.m_length.push_back(e.length_m);
        g.m_speed.push_back(e.speed_mps);
        g.m_lanes.push_back(e.lanes);
        g.m_priority.push_back(e.priority);
        g.m_class.push_back(e.road_class);
        g.m_traffic_light.push_back(e.traffic_light);
        g.m_shape_xy.insert(g.m_shape_xy.end(), e.shape_xy.begin(), e.shape_xy.end());
        if (g.m_geo)
            g.m_shape_lonlat.insert(g.m_shape_lonlat.end(), e.shape_lonlat.begin(),
                                    e.shape_lonlat.end());
        g.m_first_shape.push_back(static_cast<std::uint32_t>(g.m_shape_xy.size()));
        g.m_ids.push_back(std::move(e.id));
        g.m_names.push_back(std::move(e.name));
    }
    g.m_index_of = std::move(m_index_of);

    // Sort transitions by (from, to) and merge duplicates: one transition per edge pair.
    std::stable_sort(m_transitions.begin(), m_transitions.end(), [](const auto& a, const auto& b) {
        return std::tie(a.from, a.to) < std::tie(b.from, b.to);
    });
    m_transitions.erase(
        std::unique(m_transitions.begin(), m_transitions.end(),
                    [](const auto& a, const auto& b) { return a.from == b.from && a.to == b.to; }),
        m_transitions.end());
    const std::size_t m = m_transitions.size();
    g.m_first_out.assign(n + 1, 0);
    for (const auto& t : m_transitions) {
        g.m_transition_source.push_back(t.from);
        g.m_transition_target.push_back(t.to);
        g.m_turn.push_back(t.turn);
        g.m_turn_angle.push_back(
            t.angle ? *t.angle
                    : turn_angle_deg(g.shape_xy(EdgeIndex(t.from)), g.shape_xy(EdgeIndex(t.to))));
        ++g.m_first_out[t.from + 1];
    }
    std::partial_sum(g.m_first_out.begin(), g.m_first_out.end(), g.m_first_out.begin());

    g.m_first_in.assign(n + 1, 0);
    for (const auto& t : m_transitions) ++g.m_first_in[t.to + 1];
    std::partial_sum(g.m_first_in.begin(), g.m_first_in.end(), g.m_first_in.begin());
    g.m_in_transition.resize(m);
    std::vector<std::uint32_t> fill(g.m_first_in.begin(), g.m_first_in.end() - 1);
    for (std::uint32_t t = 0; t < m; ++t) g.m_in_transition[fill[g.m_transition_target[t]]++] = t;
    return g;
}

RoadGraph induced_subgraph(const RoadGraph& g, const std::vector<bool>& keep) {
    RoadGraphBuilder b;
    std::vector<std::uint32_t> new_index(g.num_edges(), EdgeIndex::kInvalid);
    for (std::size_t i = 0; i < g.num_edges(); ++i) {
        if (!keep[i]) continue;
        const EdgeIndex e(static_cast<std::uint32_t>(i));
        EdgeSpec spec;
        spec.id = g.edge_id(e);
        spec.name = g.name(e);
        spec.from_junction = g.junction_id(g.from_junction(e));
        spec.to_junction = g.junction_id(g.to_junction(e));
        spec.length_m = g.length_m(e);
        spec.speed_mps = g.speed_mps(e);
        spec.lanes = g.lanes(e);
        spec.road_class = g.road_class(e);
        spec.priority = g.priority(e);
        spec.traffic_light = g.traffic_light(e);
        const auto xy = g.shape_xy(e);
        spec.shape_xy.assign(xy.begin(), xy.end());
        const auto ll = g.shape_lonlat(e);
        spec.shape_lonlat.assign(ll.begin(), ll.end());
        new_index[i] = b.add_edge(std::move(spec)).value();
    }
    for (std::size_t t = 0; t < g.num_transitions(); ++t) {
        const TransitionIndex ti(static_cast<std::uint32_t>(t));
        const auto from = new_index[g.transition_source(ti).value()];
        const auto to = new_index[g.transition_target(ti).value()];
        if (from != EdgeIndex::kInvalid && to != EdgeIndex::kInvalid)
            b.add_transition(EdgeIndex(from), EdgeIndex(to), g.turn(ti), g.turn_angle_deg(ti));
    }
    return std::move(b).build();
}

}  // namespace routepref::graph
