#pragma once
// log G(o, a) for one origin o and every edge a: the summed weight exp(-cost) of all paths
// from o to a (paths may pass a and come back). Used by destination prediction, where
// Z(B, d) / Z(A, d) = G(B, d) / G(A, d) (the returns to d cancel).
//
// Scaled like the backward pass (likelihood.hpp), mirrored: Dijkstra from o gives
// pot[a] = cheapest cost o -> a; x[a] = G(o, a) exp(pot[a]) satisfies
//   x[a] = [a == o] + sum over moves k -> a of exp(-(c + pot[k] - pot[a])) x[k]
// with every weight <= 1, solved by Gauss-Seidel sweeps in settle order. Exact at any trip
// length; log G = log x - pot.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "graph/road_graph.hpp"
#include "maxent/likelihood.hpp"

namespace routepref::maxent {

class OriginSolver {
  public:
    explicit OriginSolver(const graph::RoadGraph& graph);

    // Fills log_paths()[a] = log G(origin, a); -inf where a cannot be reached.
    PassStatus solve(const Eigen::VectorXd& edge_cost, const Eigen::VectorXd& transition_cost,
                     std::uint32_t origin, const SolverOptions& options = {});
    const std::vector<double>& log_paths() const { return m_log; }
    // Edges reachable from the origin, in settle order.
    const std::vector<std::uint32_t>& order() const { return m_order; }

  private:
    const graph::RoadGraph& m_graph;
    std::vector<double> m_pot, m_x, m_weight, m_log;
    std::vector<std::uint32_t> m_order;
};

}  // namespace routepref::maxent
