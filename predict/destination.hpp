#pragma once
// Destination prediction (PROCAB, Ziebart et al. 2008): for a partial trip A -> ... -> B,
//   P(d | trip so far) ∝ P(d) · Z(B, d) / Z(A, d) = P(d) · G(B, d) / G(A, d)
// (the returns to d cancel: Z(k, d) = G(k, d) / G(d, d), see maxent/path_sums.hpp): rows A
// and B of G come from one transposed solve of width two with the model's factorisation. With the
// origin alone (A = B) the posterior is the prior restricted to the destinations reachable from A.
// The prior counts the destinations of the trip log with additive smoothing, so unseen edges keep
// some mass.
#include <Eigen/Core>
#include <vector>

#include "graph/road_graph.hpp"
#include "maxent/path_sums.hpp"

namespace routepref::predict {

struct DestinationPrior {
    std::vector<double> log_prior;  // per edge, normalised
    // counts[e] trips ended on edge e; alpha is added to every edge.
    static DestinationPrior from_counts(const std::vector<double>& counts, double alpha = 0.5);
};

struct Area {
    double lon = 0, lat = 0;  // centroid of the area's mass (lon/lat; x/y on metric graphs)
    double probability = 0;
    int cell_x = 0, cell_y = 0;
};

class DestinationPredictor {
  public:
    // `sums` (the model's factorisation, RouteModel::path_sums) must outlive the predictor.
    DestinationPredictor(const graph::RoadGraph& graph, const maxent::PathSums& sums,
                         DestinationPrior prior);

    // Posterior over destination edges given the trip so far (at least its first edge):
    // prior(d) Z(B, d) / Z(A, d) for A its first and B its current edge, and zero for the edges
    // it passed before B (a trip ends on its first arrival).
    std::vector<double> posterior(const std::vector<graph::EdgeIndex>& partial) const;

    // The k most probable destination edges of a posterior.
    static std::vector<std::pair<graph::EdgeIndex, double>> top_k(const std::vector<double>& p,
                                                                  int k);
    // The posterior mass grouped into square cells of `cell_m` metres, most probable first.
    std::vector<Area> areas(const std::vector<double>& p, double cell_m) const;
    // Centroid (xy, metres) of the posterior mass over the edges' midpoints.
    graph::XY centroid_xy(const std::vector<double>& p) const;
    graph::XY midpoint_xy(graph::EdgeIndex e) const { return m_mid_xy[e.value()]; }

  private:
    const graph::RoadGraph& m_graph;
    const maxent::PathSums& m_sums;
    DestinationPrior m_prior;
    std::vector<graph::XY> m_mid_xy;
    std::vector<graph::LonLat> m_mid_lonlat;
};

}  // namespace routepref::predict
