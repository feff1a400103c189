#pragma once
// Edge-based shortest paths: the search runs over edges, so per-transition (turn) costs
// count. A path's cost is the sum of the costs of every edge on it after the first, plus the
// cost of every transition taken; the first edge's cost is the same for every path from it
// and is left out (this matches the MaxEnt model, see maxent/likelihood.hpp).
#include <Eigen/Core>
#include <functional>
#include <limits>
#include <optional>
#include <vector>

#include "graph/road_graph.hpp"

namespace routepref::graph {

struct Path {
    std::vector<EdgeIndex> edges;
    double cost = 0;
};

// Lower bound on the remaining cost from an edge to the target (A*, e.g. graph/landmarks.hpp);
// must be admissible.
// Empty means plain Dijkstra.
using Heuristic = std::function<double(EdgeIndex)>;

// Costs must be non-negative. Returns nullopt when `to` cannot be reached from `from`.
std::optional<Path> shortest_path(const RoadGraph& graph, const Eigen::VectorXd& edge_cost,
                                  const Eigen::VectorXd& transition_cost, EdgeIndex from,
                                  EdgeIndex to, const Heuristic& heuristic = {});

// Strongly connected components of the edge graph (Boost.Graph). component[e] in
// [0, count); components are numbered so that 0 is the largest.
struct Components {
    std::vector<std::uint32_t> component;
    std::size_t count = 0;
    std::size_t largest_size = 0;
};
Components strong_components(const RoadGraph& graph);

// The edge nearest to a point (lon/lat on geo-referenced graphs), and its distance in metres.
struct Snap {
    EdgeIndex edge;
    double distance_m = 0;
};
std::optional<Snap> nearest_edge(const RoadGraph& graph, LonLat point);

// nearest_edge's answer, the same edge and distance to the bit, for many queries on one graph:
// edges binned by the lon/lat boxes of their segments on a grid of about 200 m cells, searched
// in rings around the point until no unsearched cell can hold a nearer edge.
class EdgeLocator {
  public:
    explicit EdgeLocator(const RoadGraph& graph);
    // None when the graph is not geo-referenced, or no edge lies within max_m.
    std::optional<Snap> nearest(LonLat point,
                                double max_m = std::numeric_limits<double>::infinity()) const;

  private:
    const RoadGraph& m_graph;
    double m_lon0 = 0, m_lat0 = 0, m_cell_lon = 1, m_cell_lat = 1;
    int m_nx = 0, m_ny = 0;
    std::vector<std::uint32_t> m_first;  // cell c's edges: m_edges[m_first[c] .. m_first[c + 1])
    std::vector<std::uint32_t> m_edges;
};

}  // namespace routepref::graph
