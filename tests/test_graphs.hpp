#pragma once
// Small graphs for tests: hand-drawn ones and seeded random grids with every movement
// (U-turns included) allowed at each junction.
#include <random>
#include <string>

#include "graph/road_graph.hpp"

namespace routepref::testing {

// A rows x cols grid of junctions `spacing` metres apart, two edges per street, road classes
// and lanes varied by position, traffic lights at every third junction, every movement at a
// junction allowed with its geometric turn class.
inline graph::RoadGraph grid_graph(int rows, int cols, unsigned seed, double spacing = 100) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> speed(8.0, 20.0);
    graph::RoadGraphBuilder b;
    auto jid = [&](int r, int c) {  // (not "j" + s: GCC 12 -Wrestrict misfires on it)
        return std::string("j").append(std::to_string(r)).append("_").append(std::to_string(c));
    };
    const graph::RoadClass classes[] = {graph::RoadClass::primary, graph::RoadClass::residential,
                                        graph::RoadClass::secondary};
    auto add = [&](int r1, int c1, int r2, int c2) {
        graph::EdgeSpec e;
        e.id = jid(r1, c1) + "-" + jid(r2, c2);
        e.from_junction = jid(r1, c1);
        e.to_junction = jid(r2, c2);
        e.shape_xy = {{c1 * spacing, r1 * spacing}, {c2 * spacing, r2 * spacing}};
        e.length_m = spacing * (0.8 + 0.4 * std::uniform_real_distribution<double>()(rng));
        e.speed_mps = speed(rng);
        e.lanes = 1 + (r1 + c1) % 2;
        e.road_class = classes[(r1 * 7 + c1 * 3 + r2) % 3];
        e.traffic_light = (r2 * cols + c2) % 3 == 0;
        b.add_edge(std::move(e));
    };
    for (int r = 0; r < rows; ++r)
        for (int c = 0; c < cols; ++c) {
            if (c + 1 < cols) add(r, c, r, c + 1), add(r, c + 1, r, c);
            if (r + 1 < rows) add(r, c, r + 1, c), add(r + 1, c, r, c);
        }
    graph::RoadGraph g0 = graph::RoadGraphBuilder(b).build();
    for (std::size_t e = 0; e < g0.num_edges(); ++e)
        for (std::size_t a = 0; a < g0.num_edges(); ++a)
            if (g0.to_junction(graph::EdgeIndex(e)) == g0.from_junction(graph::EdgeIndex(a))) {
                const double angle = graph::turn_angle_deg(g0.shape_xy(graph::EdgeIndex(e)),
                                                           g0.shape_xy(graph::EdgeIndex(a)));
                b.add_transition(graph::EdgeIndex(e), graph::EdgeIndex(a),
                                 graph::turn_class_from_angle(angle), angle);
            }
    return std::move(b).build();
}

}  // namespace routepref::testing
