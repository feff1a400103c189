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

namespace {

double parse_number(std::string_view s, int line) {
    double v = 0;
    auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec != std::errc() || p != s.data() + s.size())
        throw std::runtime_error("tiny graph line " + std::to_string(line) + ": '" +
                                 std::string(s) + "' is not a number");
    return v;
}

}  // namespace

RoadGraph parse_tiny_graph(std::string_view text) {
    std::unordered_map<std::string, XY> junctions;
    std::unordered_map<std::string, std::vector<XY>> shapes;  // for the turn angles
    RoadGraphBuilder builder;
    struct Turn {
        std::string from, to, cls;
        int line;
    };
    std::vector<Turn> turns;
    std::istringstream in{std::string(text)};
    std::string raw;
    int line = 0;
    auto fail = [&](const std::string& what) {
        throw std::runtime_error("tiny graph line " + std::to_string(line) + ": " + what);
    };
    while (std::getline(in, raw)) {
        ++line;
        raw = raw.substr(0, raw.find('#'));
        std::istringstream words(raw);
        std::vector<std::string> w;
        for (std::string s; words >> s;) w.push_back(s);
        if (w.empty()) continue;
        if (w[0] == "junction") {
            if (w.size() != 4) fail("expected 'junction NAME X Y'");
            junctions[w[1]] = {parse_number(w[2], line), parse_number(w[3], line)};
        } else if (w[0] == "edge") {
            if (w.size() < 4) fail("expected 'edge ID FROM TO [key=value...]'");
            if (!junctions.count(w[2]) || !junctions.count(w[3])) fail("unknown junction");
            EdgeSpec e;
            e.id = w[1];
            e.from_junction = w[2];
            e.to_junction = w[3];
            e.shape_xy = {junctions[w[2]], junctions[w[3]]};
            e.length_m = polyline_length_m(e.shape_xy);
            e.speed_mps = 13.89;
            for (std::size_t i = 4; i < w.size(); ++i) {
                const auto eq = w[i].find('=');
                if (eq == std::string::npos) fail("expected key=value, got '" + w[i] + "'");
                const std::string key = w[i].substr(0, eq), value = w[i].substr(eq + 1);
                if (key == "speed")
                    e.speed_mps = parse_number(value, line);
                else if (key == "lanes")
                    e.lanes = static_cast<int>(parse_number(value, line));
                else if (key == "priority")
                    e.priority = static_cast<int>(parse_number(value, line));
                else if (key == "light")
                    e.traffic_light = parse_number(value, line) != 0;
                else if (key == "length")
                    e.length_m = parse_number(value, line);
                else if (key == "class") {
                    bool known = false;
                    e.road_class = road_class_from_type(value, &known);
                    if (!known && value != "other") fail("unknown road class '" + value + "'");
                } else
                    fail("unknown key '" + key + "'");
            }
            shapes[e.id] = e.shape_xy;
            try {
                builder.add_edge(std::move(e));
            } catch (const std::invalid_argument& ex) {
                fail(ex.what());
            }
        } else if (w[0] == "turn") {
            if (w.size() != 3 && w.size() != 4) fail("expected 'turn FROM TO [class]'");
            turns.push_back({w[1], w[2], w.size() == 4 ? w[3] : "", line});
        } else {
            fail("unknown statement '" + w[0] + "'");
        }
    }
    // Transitions are resolved after all edges so that a file may list them in any order.
    for (const auto& t : turns) {
        line = t.line;
        auto from = builder.find_edge(t.from), to = builder.find_edge(t.to);
        if (!from || !to) fail("turn between unknown edges");
        const double angle = turn_angle_deg(shapes[t.from], shapes[t.to]);
        TurnClass cls = turn_class_from_angle(angle);
        if (t.cls == "straight")
            cls = TurnClass::straight;
        else if (t.cls == "left")
            cls = TurnClass::left;
        else if (t.cls == "right")
            cls = TurnClass::right;
        else if (t.cls == "uturn")
            cls = TurnClass::uturn;
        else if (!t.cls.empty())
            fail("unknown turn class '" + t.cls + "'");
        builder.add_transition(*from, *to, cls, angle);
    }
    return std::move(builder).build();
}

}  // namespace routepref::graph
