#pragma once
// graph::RoadGraph: the immutable edge-based road graph. States are directed road edges;
// transitions are the movements allowed from one edge to the next. Storage is CSR over
// edges (outgoing and incoming transitions) and one flat array per attribute.
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "graph/geometry.hpp"
#include "graph/ids.hpp"
#include "graph/road_class.hpp"

namespace routepref::graph {

// What a builder needs to know of one edge. Units: metres, metres per second.
struct EdgeSpec {
    std::string id;
    std::string name;  // street name, may be empty
    std::string from_junction;
    std::string to_junction;
    double length_m = 0;
    double speed_mps = 0;
    int lanes = 1;
    RoadClass road_class = RoadClass::other;
    int priority = 0;
    bool traffic_light = false;        // a traffic light at the end of the edge
    std::vector<XY> shape_xy;          // metres
    std::vector<LonLat> shape_lonlat;  // empty when the network is not geo-referenced
};

class RoadGraph {
  public:
    std::size_t num_edges() const { return m_ids.size(); }
    std::size_t num_transitions() const { return m_transition_target.size(); }
    std::size_t num_junctions() const { return m_junction_ids.size(); }
    bool geo_referenced() const { return m_geo; }

    // Edge attributes.
    const std::string& edge_id(EdgeIndex e) const { return m_ids[e.value()]; }
    const std::string& name(EdgeIndex e) const { return m_names[e.value()]; }
    std::optional<EdgeIndex> find_edge(std::string_view id) const;
    JunctionIndex from_junction(EdgeIndex e) const { return m_from[e.value()]; }
    JunctionIndex to_junction(EdgeIndex e) const { return m_to[e.value()]; }
    const std::string& junction_id(JunctionIndex j) const { return m_junction_ids[j.value()]; }
    double length_m(EdgeIndex e) const { return m_length[e.value()]; }
    double speed_mps(EdgeIndex e) const { return m_speed[e.value()]; }
    double travel_time_s(EdgeIndex e) const { return m_length[e.value()] / m_speed[e.value()]; }
    int lanes(EdgeIndex e) const { return m_lanes[e.value()]; }
    RoadClass road_class(EdgeIndex e) const { return m_class[e.value()]; }
    int priority(EdgeIndex e) const { return m_priority[e.value()]; }
    bool traffic_light(EdgeIndex e) const { return m_traffic_light[e.value()]; }
    std::span<const XY> shape_xy(EdgeIndex e) const;
    std::span<const LonLat> shape_lonlat(EdgeIndex e) const;

    // Transitions: outgoing ones of edge e are [first_out(e), first_out(e+1)).
    std::span<const std::uint32_t> first_out() const { return m_first_out; }
    std::span<const std::uint32_t> transition_targets() const { return m_transition_target; }
    std::span<const std::uint32_t> transition_sources() const { return m_transition_source; }
    // Incoming transitions of edge e: in_transitions()[first_in(e) .. first_in(e+1)) are
    // transition indices.
    std::span<const std::uint32_t> first_in() const { return m_first_in; }
    std::span<const std::uint32_t> in_transitions() const { return m_in_transition; }

    EdgeIndex transition_source(TransitionIndex t) const {
        return EdgeIndex(m_transition_source[t.value()]);
    }
    EdgeIndex transition_target(TransitionIndex t) const {
        return EdgeIndex(m_transition_target[t.value()]);
    }
    TurnClass turn(TransitionIndex t) const { return m_turn[t.value()]; }
    double turn_angle_deg(TransitionIndex t) const { return m_turn_angle[t.value()]; }
    std::optional<TransitionIndex> find_transition(EdgeIndex from, EdgeIndex to) const;

  private:
    friend class RoadGraphBuilder;

    std::vector<std::string> m_ids, m_names;
    std::unordered_map<std::string, std::uint32_t> m_index_of;
    std::vector<std::string> m_junction_ids;
    std::vector<JunctionIndex> m_from, m_to;
    std::vector<double> m_length, m_speed;
    std::vector<int> m_lanes, m_priority;
    std::vector<RoadClass> m_class;
    std::vector<bool> m_traffic_light;
    std::vector<std::uint32_t> m_first_shape;  // num_edges + 1
    std::vector<XY> m_shape_xy;
    std::vector<LonLat> m_shape_lonlat;  // same layout as m_shape_xy when geo-referenced
    bool m_geo = false;

    std::vector<std::uint32_t> m_first_out, m_transition_source, m_transition_target;
    std::vector<TurnClass> m_turn;
    std::vector<double> m_turn_angle;
    std::vector<std::uint32_t> m_first_in, m_in_transition;
};

// Collects edges and transitions in any order and freezes them into a RoadGraph.
class RoadGraphBuilder {
  public:
    // Throws std::invalid_argument on a duplicate edge id.
    EdgeIndex add_edge(EdgeSpec spec);
    // A movement from one edge to the next; `turn_angle_deg` defaults to the geometric angle.
    // Duplicate pairs are merged (the first one's turn class is kept).
    void add_transition(EdgeIndex from, EdgeIndex to, TurnClass turn,
                        std::optional<double> turn_angle_deg = std::nullopt);
    std::optional<EdgeIndex> find_edge(std::string_view id) const;
    std::size_t num_edges() const { return m_edges.size(); }
    RoadGraph build() &&;

  private:
    struct PendingTransition {
        std::uint32_t from, to;
        TurnClass turn;
        std::optional<double> angle;
    };
    std::vector<EdgeSpec> m_edges;
    std::unordered_map<std::string, std::uint32_t> m_index_of;
    std::vector<PendingTransition> m_transitions;
};

// The subgraph of the edges with keep[e] set and the transitions between them (for example
// the largest strongly connected component). Edge order is preserved.
RoadGraph induced_subgraph(const RoadGraph& graph, const std::vector<bool>& keep);

}  // namespace routepref::graph
