#pragma once
// MaxEnt IRL (Ziebart et al. 2008) on the edge-based road graph: the log-likelihood of trips
// and its gradient.
//
// Model. A trip is an edge sequence e0..eT from its origin e0 to its destination eT. Taking
// the move k -> a costs c(k,a) = theta . g(k,a) + theta . f(a) (transition features, then
// the features of the edge entered). P(trip | e0, eT) = exp(-sum of move costs) / Z(e0, eT)
// where Z sums over all paths from e0 that end the first time they reach eT (the
// destination absorbs). The origin edge's own features are the same for every path and are
// not charged. NLL = sum over trips of [cost(trip) + log Z(e0, eT)]; its gradient is the
// observed minus the expected feature counts.
//
// Two algorithms, one result. The fast one (Likelihood::evaluate, see likelihood.cpp)
// factorises I - M once and solves every destination with two triangular solves; it is used
// wherever Z at the origins stays far above the underflow limit. The scaled passes below are
// exact for any trip length and take over for the remaining destinations (and when the
// factorisation fails because the weights leave the convergent region).
//
// Scaled passes, per destination d (one workspace per thread):
//  1. Dijkstra on the reversed graph gives pot[k] = cheapest cost k -> d and a settle order.
//  2. Scaled backward pass: Z(k, d) = exp(-pot[k]) w[k] with
//       w[k] = sum_a exp(-(c(k,a) + pot[a] - pot[k])) w[a],  w[d] = 1.
//     Every scaled weight is <= 1 and w >= 1, so nothing underflows however long the trip
//     (log Z = log w - pot). The fixed point is found by Gauss-Seidel sweeps in settle
//     order: the cheapest successor of each edge is updated before the edge, so one sweep
//     already carries every shortest path and later sweeps only add the mass of detours;
//     they converge geometrically at the rate at which detours lose weight.
//  3. Forward pass for all trips to d at once: expected visits x = x0 + P^T x with the
//     policy P(k,a) = exp(-(c + pot[a] - pot[k])) w[a] / w[k], by Gauss-Seidel sweeps in
//     reverse settle order (flow runs towards d), then expected move counts x[k] P(k,a).
//  Cost per destination: one Dijkstra plus O(transitions) per sweep, independent of the
//  number of trips; memory O(edges + transitions) per thread.
//
// Divergence. Z is finite only while every cycle costs enough (spectral radius of
// M = exp(-c) below 1). A pass that does not converge within `max_sweeps`, or whose weights
// exceed 1e250, reports `diverged`; the likelihood is then +inf. The trainer keeps its line
// search inside the convergent region (see trainer.hpp).
#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <vector>

#include "graph/features.hpp"
#include "graph/road_graph.hpp"

namespace routepref::maxent {

struct Trip {
    std::vector<std::uint32_t> edges;  // edge indices, origin first, destination last
};

struct SolverOptions {
    double tolerance = 1e-14;  // largest relative change of a sweep at convergence
    int max_sweeps = 5000;
    // Solve destinations through one shared sparse LU where that is numerically safe;
    // false forces the scaled per-destination passes everywhere (for tests).
    bool shared_factorisation = true;
};

enum class PassStatus { converged, diverged };

// Backward and forward passes for one destination. Reusable: buffers are sized once.
class DestinationSolver {
  public:
    explicit DestinationSolver(const graph::RoadGraph& graph);

    // Move costs: transition_cost[t] + edge_cost[target(t)]. Must be >= 0.
    PassStatus backward(const Eigen::VectorXd& edge_cost, const Eigen::VectorXd& transition_cost,
                        std::uint32_t destination, const SolverOptions& options = {});
    // log Z(k, d) of the last backward pass; -inf where d cannot be reached from k.
    double log_z(std::uint32_t k) const;
    bool reaches(std::uint32_t k) const;
    // P(take transition t | at its source edge) under the last backward pass.
    double policy(std::uint32_t t) const { return m_policy[t]; }

    // Expected visits from `seeds` (edge, number of trips starting there) after backward().
    // Fills expected_moves()[t] = expected number of times transition t is taken.
    PassStatus forward(std::span<const std::pair<std::uint32_t, double>> seeds,
                       const SolverOptions& options = {});
    const std::vector<double>& expected_moves() const { return m_moves; }
    // Sweeps used by the last backward and forward passes (for benchmarks).
    int backward_sweeps() const { return m_backward_sweeps; }
    int forward_sweeps() const { return m_forward_sweeps; }
    // Edges that can reach the destination, in increasing potential.
    const std::vector<std::uint32_t>& order() const { return m_order; }

  private:
    const graph::RoadGraph& m_graph;
    std::uint32_t m_destination = 0;
    std::vector<double> m_pot, m_w, m_x, m_seed, m_policy, m_moves, m_move_cost;
    std::vector<std::uint32_t> m_order;
    std::vector<double> m_seed_in_order;
    std::vector<std::uint32_t> m_touched_transitions;
    int m_backward_sweeps = 0, m_forward_sweeps = 0;
};

struct Evaluation {
    double nll = 0;            // sum over trips; +inf when diverged
    Eigen::VectorXd gradient;  // d nll / d theta
    bool diverged = false;
    std::size_t trips = 0;
    std::size_t scaled_destinations = 0;  // solved by the scaled passes (see evaluate())
    std::size_t factor_nonzeros = 0;  // nonzeros of the L and U factors of I - M and its transpose
    std::size_t solve_blocks = 0;     // blocks of right-hand sides solved with them
};

// The likelihood of a fixed set of trips on a fixed graph and feature set. Trips are
// validated once (consecutive edges must be transitions; the destination must not appear
// before the end): std::invalid_argument names the bad trip.
class Likelihood {
  public:
    Likelihood(const graph::RoadGraph& graph, const graph::FeatureMatrices& features,
               const std::vector<Trip>& trips);

    // Negative log-likelihood and gradient at theta; threads <= 0 means all cores. The result
    // is bit-for-bit the same for any thread count.
    Evaluation evaluate(const Eigen::VectorXd& theta, int threads = 0,
                        const SolverOptions& options = {}) const;

    std::size_t num_destinations() const { return m_destinations.size(); }
    std::size_t num_trips() const { return m_num_trips; }
    // Observed feature counts summed over all trips (ordered as features.names).
    const Eigen::VectorXd& observed_total() const { return m_observed_total; }

  private:
    struct Destination {
        std::uint32_t edge;
        std::vector<std::pair<std::uint32_t, double>> origins;  // (origin, trips)
        Eigen::VectorXd observed;  // summed feature counts of its trips
        std::size_t trips = 0;
    };
    const graph::RoadGraph& m_graph;
    const graph::FeatureMatrices& m_features;
    std::vector<Destination> m_destinations;
    Eigen::VectorXd m_observed_total;
    std::size_t m_num_trips = 0;
};

// Feature counts of one path (edge features of every edge after the first, transition
// features of every move). Throws std::invalid_argument if a move is not a transition.
Eigen::VectorXd path_features(const graph::RoadGraph& graph, const graph::FeatureMatrices& features,
                              std::span<const std::uint32_t> edges);

}  // namespace routepref::maxent
