#pragma once
// The oracle of a graph made twice (another element order, a saved copy read back): every
// attribute of every edge and transition, to the bit.
#include <gtest/gtest.h>

#include "graph/road_graph.hpp"

namespace routepref {

inline void expect_same_graph(const graph::RoadGraph& a, const graph::RoadGraph& b) {
    ASSERT_EQ(a.num_edges(), b.num_edges());
    ASSERT_EQ(a.num_transitions(), b.num_transitions());
    EXPECT_EQ(a.geo_referenced(), b.geo_referenced());
    for (std::uint32_t i = 0; i < a.num_edges(); ++i) {
        const graph::EdgeIndex e(i);
        EXPECT_EQ(a.edge_id(e), b.edge_id(e));
        EXPECT_EQ(a.name(e), b.name(e));
        EXPECT_EQ(a.junction_id(a.from_junction(e)), b.junction_id(b.from_junction(e)));
        EXPECT_EQ(a.junction_id(a.to_junction(e)), b.junction_id(b.to_junction(e)));
        EXPECT_EQ(a.length_m(e), b.length_m(e)) << a.edge_id(e);
        EXPECT_EQ(a.speed_mps(e), b.speed_mps(e));
        EXPECT_EQ(a.lanes(e), b.lanes(e));
        EXPECT_EQ(a.road_class(e), b.road_class(e));
        EXPECT_EQ(a.priority(e), b.priority(e));
        EXPECT_EQ(a.traffic_light(e), b.traffic_light(e)) << a.edge_id(e);
        const auto xa = a.shape_xy(e), xb = b.shape_xy(e);
        ASSERT_EQ(xa.size(), xb.size()) << a.edge_id(e);
        for (std::size_t k = 0; k < xa.size(); ++k) {
            EXPECT_EQ(xa[k].x, xb[k].x);
            EXPECT_EQ(xa[k].y, xb[k].y);
        }
        const auto la = a.shape_lonlat(e), lb = b.shape_lonlat(e);
        ASSERT_EQ(la.size(), lb.size()) << a.edge_id(e);
        for (std::size_t k = 0; k < la.size(); ++k) {
            EXPECT_EQ(la[k].lon, lb[k].lon);
            EXPECT_EQ(la[k].lat, lb[k].lat);
        }
    }
    for (std::uint32_t i = 0; i < a.num_transitions(); ++i) {
        const graph::TransitionIndex t(i);
        EXPECT_EQ(a.transition_source(t), b.transition_source(t));
        EXPECT_EQ(a.transition_target(t), b.transition_target(t));
        EXPECT_EQ(a.turn(t), b.turn(t));
        EXPECT_EQ(a.turn_angle_deg(t), b.turn_angle_deg(t));
    }
}

}  // namespace routepref
