#pragma once
// Candidate search of the map matcher: the edges near a GPS point, each with where the point
// projects onto it. An R-tree (Boost.Geometry) over the edges' segments in a local metric
// projection centred on the network. Also the network's area, so that a point beyond the map's
// edge is told apart from a point inside it that matches no road.
#include <memory>
#include <vector>

#include "graph/geometry.hpp"
#include "graph/road_graph.hpp"

namespace routepref::matching {

struct Candidate {
    graph::EdgeIndex edge;
    double offset = 0;    // metres from the edge's start (in edge length units)
    double distance = 0;  // from the point to the edge (m)
    graph::XY at;         // the point's projection onto the edge, local metres
};

class CandidateIndex {
  public:
    // Throws std::invalid_argument for a network that is not geo-referenced.
    explicit CandidateIndex(const graph::RoadGraph& graph);
    ~CandidateIndex();
    CandidateIndex(const CandidateIndex&) = delete;
    CandidateIndex& operator=(const CandidateIndex&) = delete;

    // lon/lat -> the index's local metres (equirectangular about the network's centre).
    graph::XY to_local(graph::LonLat p) const;
    // The edges within radius_m of p, at most max_candidates of them, nearest first (ties by
    // edge); each edge once, at its nearest projection.
    std::vector<Candidate> near(graph::XY p, double radius_m, int max_candidates) const;
    // Whether p lies in the network's area: a grid of kAreaCell_m cells, those within one cell
    // of a road's shape, and every cell they enclose (a park, a river bend) that cannot be
    // reached from beyond the map without crossing one. A real extract ends where its
    // polygon does; a bounding box would count the sea and the next town as inside.
    bool inside_area(graph::XY p) const;
    static constexpr double kAreaCell_m = 200;

    // The straight distance across the junction of a transition: from the end of one edge's
    // shape to the start of the next. Edge lengths stop at the junction; without this a route
    // through large junctions looks shorter than the vehicle's path, and a detour that adds
    // the missing metres would fit the points better than the road taken.
    double junction_m(std::uint32_t transition) const { return m_junction_m[transition]; }

  private:
    void build_area();
    struct Tree;
    std::unique_ptr<Tree> m_tree;
    std::vector<std::vector<graph::XY>> m_shapes;  // per edge, local metres
    std::vector<double> m_scale;                   // edge length / shape length
    std::vector<double> m_junction_m;              // per transition
    // the area grid: cell (i, j) covers x0 + i * cell, y0 + j * cell; row-major, true inside
    std::vector<bool> m_area;
    double m_area_x0 = 0, m_area_y0 = 0;
    int m_area_nx = 0, m_area_ny = 0;
    double m_lon0 = 0, m_lat0 = 0, m_kx = 1, m_ky = 1;
};

}  // namespace routepref::matching
