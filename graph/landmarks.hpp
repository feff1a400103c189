#pragma once
// A* bounds from landmarks (ALT: Goldberg & Harrelson 2005). For a landmark L the triangle
// inequality gives d(v, t) >= d(L, t) - d(L, v) and d(v, t) >= d(v, L) - d(t, L), with
// distances under the same edge and transition costs as the search; the bound is the largest
// of these over the landmarks, and it is consistent, so A* with it settles each edge once and
// finds a least-cost path.
//
// Why landmarks and not the straight line: a learned cost is mostly per edge entered and per
// turn, not per metre, so the cheapest cost per metre of any edge (a long, cheap motorway
// stretch) bounds the rest of a city route by a few percent of its cost, and A* settled
// nearly the whole graph. Landmark distances are costs themselves and bound it closely.
//
// Landmarks are chosen far apart ("farthest" selection) inside the largest strongly connected
// component, where every distance is finite; a deterministic choice, so every process that
// builds them for the same costs answers the same. Distances are stored as floats, those
// from a landmark rounded up and those to it rounded down, so that the bound computed from
// them is still a lower bound: half the memory of doubles (2 x count x 4 bytes per edge).
#include <Eigen/Core>
#include <vector>

#include "graph/road_graph.hpp"
#include "graph/shortest_path.hpp"

namespace routepref::graph {

class Landmarks {
  public:
    // Costs as for shortest_path (non-negative). 2 x count searches over the whole graph.
    Landmarks(const RoadGraph& graph, const Eigen::VectorXd& edge_cost,
              const Eigen::VectorXd& transition_cost, int count = 16);

    const std::vector<EdgeIndex>& edges() const { return m_landmarks; }

    // Lower bound on the cost of the rest of a path from an edge to `to`, from the `active`
    // landmarks that bound the whole query from `from` best (fewer terms per edge settled).
    Heuristic towards(EdgeIndex from, EdgeIndex to, int active = 4) const;

  private:
    // Bound on d(v, to) from landmark i, given lower bound `to_from` on d(L, to) and upper
    // bound `to_to` on d(to, L); 0 where a distance is infinite (no information).
    double bound(std::size_t v, std::size_t i, double to_from, double to_to) const;

    std::size_t m_count = 0;
    std::vector<EdgeIndex> m_landmarks;
    // Per edge v, landmark i at v * m_count + i: d(L_i, v) rounded up, d(v, L_i) rounded down.
    std::vector<float> m_from_up, m_to_down;
};

}  // namespace routepref::graph
