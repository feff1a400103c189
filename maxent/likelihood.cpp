#include "maxent/likelihood.hpp"

#include <omp.h>

#include <Eigen/Sparse>
#include <Eigen/SparseLU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <queue>
#include <stdexcept>

namespace routepref::maxent {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kOverflow = 1e250;
}  // namespace

DestinationSolver::DestinationSolver(const graph::RoadGraph& graph)
    : m_graph(graph),
      m_pot(graph.num_edges(), kInf),
      m_w(graph.num_edges(), 0.0),
      m_x(graph.num_edges(), 0.0),
      m_seed(graph.num_edges(), 0.0),
      m_policy(graph.num_transitions(), 0.0),
      m_moves(graph.num_transitions(), 0.0),
      m_move_cost(graph.num_transitions(), 0.0) {
    m_order.reserve(graph.num_edges());
}

bool DestinationSolver::reaches(std::uint32_t k) const { return m_pot[k] < kInf; }

double DestinationSolver::log_z(std::uint32_t k) const {
    return reaches(k) ? std::log(m_w[k]) - m_pot[k] : -kInf;
}

PassStatus DestinationSolver::backward(const Eigen::VectorXd& edge_cost,
                                       const Eigen::VectorXd& transition_cost,
                                       std::uint32_t destination, const SolverOptions& options) {
    const auto first_out = m_graph.first_out();
    const auto targets = m_graph.transition_targets();
    const auto first_in = m_graph.first_in();
    const auto in_t = m_graph.in_transitions();
    // Reset only what the previous destination touched.
    for (std::uint32_t k : m_order) m_pot[k] = kInf, m_w[k] = 0, m_x[k] = 0;
    for (std::uint32_t t : m_touched_transitions) m_policy[t] = 0, m_moves[t] = 0;
    m_order.clear();
    m_touched_transitions.clear();
    m_destination = destination;

    // 1. Reverse Dijkstra: pot[k] = cheapest cost of a path k -> d.
    using Item = std::pair<double, std::uint32_t>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
    m_pot[destination] = 0;
    queue.emplace(0.0, destination);
    while (!queue.empty()) {
        const auto [p, a] = queue.top();
        queue.pop();
        if (p > m_pot[a]) continue;
        m_order.push_back(a);
        for (auto i = first_in[a]; i < first_in[a + 1]; ++i) {
            const auto t = in_t[i];
            const auto k = m_graph.transition_source(graph::TransitionIndex(t)).value();
            if (k == destination) continue;  // the destination absorbs: no moves out of it
            const double c = transition_cost[t] + edge_cost[a];
            m_move_cost[t] = c;
            if (p + c < m_pot[k]) {
                m_pot[k] = p + c;
                queue.emplace(m_pot[k], k);
            }
        }
    }
    // 2. Scaled transition weights exp(-(c + pot[a] - pot[k])) <= 1, kept in m_policy.
    for (std::uint32_t k : m_order) {
        if (k == destination) continue;
        for (auto t = first_out[k]; t < first_out[k + 1]; ++t) {
            const auto a = targets[t];
            if (m_pot[a] == kInf) continue;
            m_policy[t] = std::exp(-(m_move_cost[t] + m_pot[a] - m_pot[k]));
            m_touched_transitions.push_back(t);
        }
    }
    // 3. Gauss-Seidel sweeps in settle order.
    m_w[destination] = 1;
    m_backward_sweeps = 0;
    for (;;) {
        ++m_backward_sweeps;
        double change = 0;
        for (std::size_t i = 1; i < m_order.size(); ++i) {  // m_order[0] is the destination
            const auto k = m_order[i];
            double s = 0;
            for (auto t = first_out[k]; t < first_out[k + 1]; ++t)
                s += m_policy[t] * m_w[targets[t]];
            change = std::max(change, (s - m_w[k]) / s);
            m_w[k] = s;
        }
        if (!(change <= options.tolerance)) {
            if (m_backward_sweeps >= options.max_sweeps || !(change < kInf))
                return PassStatus::diverged;
            for (std::uint32_t k : m_order)
                if (m_w[k] > kOverflow) return PassStatus::diverged;
            continue;
        }
        break;
    }
    // Turn the scaled weights into the policy P(k -> a) = m[t] w[a] / w[k].
    for (std::size_t i = 1; i < m_order.size(); ++i) {
        const auto k = m_order[i];
        for (auto t = first_out[k]; t < first_out[k + 1]; ++t)
            m_policy[t] *= m_w[targets[t]] / m_w[k];
    }
    return PassStatus::converged;
}

PassStatus DestinationSolver::forward(std::span<const std::pair<std::uint32_t, double>> seeds,
                                      const SolverOptions& options) {
    const auto first_in = m_graph.first_in();
    const auto in_t = m_graph.in_transitions();
    const auto first_out = m_graph.first_out();
    // x[a] = seed[a] + sum over moves k -> a of x[k] P(k -> a), in reverse settle order.
    // Seeds on edges that cannot reach d would be lost; trips always reach their destination.
    for (const auto& [e, n] : seeds) m_seed[e] += n;
    std::vector<double>& seed_of = m_seed_in_order;
    seed_of.resize(m_order.size());
    for (std::size_t i = 0; i < m_order.size(); ++i) seed_of[i] = m_seed[m_order[i]];
    for (const auto& [e, n] : seeds) m_seed[e] = 0;
    m_forward_sweeps = 0;
    for (;;) {
        ++m_forward_sweeps;
        double change = 0;
        for (std::size_t i = m_order.size(); i-- > 0;) {
            const auto a = m_order[i];
            double s = seed_of[i];
            for (auto j = first_in[a]; j < first_in[a + 1]; ++j) {
                const auto t = in_t[j];
                const auto k = m_graph.transition_source(graph::TransitionIndex(t)).value();
                s += m_x[k] * m_policy[t];  // policy is 0 out of d and into unreachable edges
            }
            if (s > 0) change = std::max(change, (s - m_x[a]) / s);
            m_x[a] = s;
        }
        if (change <= options.tolerance) break;
        if (m_forward_sweeps >= options.max_sweeps || !(change < kInf)) return PassStatus::diverged;
    }
    for (std::size_t i = 1; i < m_order.size(); ++i) {
        const auto k = m_order[i];
        for (auto t = first_out[k]; t < first_out[k + 1]; ++t) m_moves[t] = m_x[k] * m_policy[t];
    }
    return PassStatus::converged;
}

Eigen::VectorXd path_features(const graph::RoadGraph& graph, const graph::FeatureMatrices& f,
                              std::span<const std::uint32_t> edges) {
    Eigen::VectorXd counts = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(f.size()));
    for (std::size_t i = 1; i < edges.size(); ++i) {
        const auto t =
            graph.find_transition(graph::EdgeIndex(edges[i - 1]), graph::EdgeIndex(edges[i]));
        if (!t)
            throw std::invalid_argument("no transition from edge '" +
                                        graph.edge_id(graph::EdgeIndex(edges[i - 1])) + "' to '" +
                                        graph.edge_id(graph::EdgeIndex(edges[i])) + "'");
        for (std::size_t c = 0; c < f.edge_columns.size(); ++c)
            counts[f.edge_columns[c]] += f.edge(edges[i], static_cast<Eigen::Index>(c));
        for (std::size_t c = 0; c < f.transition_columns.size(); ++c)
            counts[f.transition_columns[c]] +=
                f.transition(t->value(), static_cast<Eigen::Index>(c));
    }
    return counts;
}

Likelihood::Likelihood(const graph::RoadGraph& graph, const graph::FeatureMatrices& features,
                       const std::vector<Trip>& trips)
    : m_graph(graph), m_features(features) {
    const auto k = static_cast<Eigen::Index>(features.size());
    m_observed_total = Eigen::VectorXd::Zero(k);
    std::map<std::uint32_t, Destination> by_destination;  // ordered: deterministic sums
    for (std::size_t i = 0; i < trips.size(); ++i) {
        const auto& edges = trips[i].edges;
        if (edges.empty()) throw std::invalid_argument("trip " + std::to_string(i) + " is empty");
        for (auto e : edges)
            if (e >= graph.num_edges())
                throw std::invalid_argument("trip " + std::to_string(i) +
                                            ": edge index out of range");
        if (edges.size() < 2) continue;  // origin == destination: probability 1, no information
        const auto d = edges.back();
        if (std::find(edges.begin(), edges.end() - 1, d) != edges.end() - 1)
            throw std::invalid_argument("trip " + std::to_string(i) +
                                        " passes its destination before the end");
        Eigen::VectorXd counts;
        try {
            counts = path_features(graph, features, edges);
        } catch (const std::invalid_argument& e) {
            throw std::invalid_argument("trip " + std::to_string(i) + ": " + e.what());
        }
        auto& dest = by_destination[d];
        if (dest.trips == 0) dest.edge = d, dest.observed = Eigen::VectorXd::Zero(k);
        dest.observed += counts;
        m_observed_total += counts;
        ++dest.trips;
        ++m_num_trips;
        auto it = std::find_if(dest.origins.begin(), dest.origins.end(),
                               [&](const auto& o) { return o.first == edges.front(); });
        if (it == dest.origins.end())
            dest.origins.emplace_back(edges.front(), 1.0);
        else
            it->second += 1;
    }
    for (auto& [d, dest] : by_destination) m_destinations.push_back(std::move(dest));
}

namespace {

// One sparse LU of A = I - M (M = exp(-move cost) over every transition) serves every
// destination. With G = A^-1, the destination-absorbing partition function is
//   z^d = G e_d / G_dd                                   (first-passage decomposition)
// and the forward pass y = (I - M_d)^-T r, r = p0 / z^d, follows from Sherman-Morrison
// (M_d drops d's outgoing moves, and z^d . r = N_d):
//   y = G^T (r - N_d e_d) + N_d e_d,  N_d = trips to d,
// so each destination costs one solve with A and one with A^T (factorised separately:
// a plain solve is twice as fast as Eigen's transposed one). Expected move counts are
// n(k,a) = y_k m(k,a) z_a for k != d. Destinations are solved in fixed blocks of
// kBlock right-hand sides, so the arithmetic does not depend on the thread count.
constexpr Eigen::Index kBlock = 8;
// Below this, z at an origin is too close to the underflow limit for the unscaled
// factorisation; that destination is solved by the scaled passes instead.
constexpr double kSmallestSafeZ = 1e-280;

using SparseLU = Eigen::SparseLU<Eigen::SparseMatrix<double>, Eigen::COLAMDOrdering<int>>;

void factorise(SparseLU& lu, const Eigen::SparseMatrix<double>& a) {
    lu.setPivotThreshold(0.0);  // I - M is an M-matrix: diagonal pivots are stable
    lu.isSymmetric(true);       // road graphs are structurally near-symmetric
    lu.compute(a);
}

}  // namespace

Evaluation Likelihood::evaluate(const Eigen::VectorXd& theta, int threads,
                                const SolverOptions& options) const {
    const auto k = static_cast<Eigen::Index>(m_features.size());
    if (theta.size() != k) throw std::invalid_argument("theta has the wrong size");
    Eigen::VectorXd edge_cost, transition_cost;
    graph::costs(m_features, theta, edge_cost, transition_cost);
    if ((edge_cost.array() < 0).any() || (transition_cost.array() < 0).any())
        throw std::invalid_argument("negative costs: weights must keep every cost >= 0");

    const auto n = static_cast<Eigen::Index>(m_graph.num_edges());
    const std::size_t nt = m_graph.num_transitions();
    const auto targets = m_graph.transition_targets();
    std::vector<std::uint32_t> sources(nt);
    std::vector<double> m(nt);
    std::vector<Eigen::Triplet<double>> entries;
    entries.reserve(static_cast<std::size_t>(n) + nt);
    for (Eigen::Index e = 0; e < n; ++e) entries.emplace_back(e, e, 1.0);
    for (std::size_t t = 0; t < nt; ++t) {
        sources[t] =
            m_graph.transition_source(graph::TransitionIndex(static_cast<std::uint32_t>(t)))
                .value();
        m[t] = std::exp(-(transition_cost[t] + edge_cost[targets[t]]));
        entries.emplace_back(sources[t], targets[t], -m[t]);
    }
    Eigen::SparseMatrix<double> a(n, n);
    a.setFromTriplets(entries.begin(), entries.end());
    SparseLU lu, lu_t;
    if (options.shared_factorisation) {
        factorise(lu, a);
        factorise(lu_t, Eigen::SparseMatrix<double>(a.transpose()));
    }
    const bool factorised = options.shared_factorisation && lu.info() == Eigen::Success &&
                            lu_t.info() == Eigen::Success;

    const std::size_t nd = m_destinations.size();
    std::vector<double> nll(nd, 0.0);
    Eigen::MatrixXd grad(k, static_cast<Eigen::Index>(nd));  // one column per destination
    std::vector<char> diverged(nd, 0);
    std::vector<char> scaled(nd, 0);  // solved by the scaled passes
    const int n_threads = threads > 0 ? threads : omp_get_max_threads();
    const auto& fe = m_features.edge;
    const auto& ft = m_features.transition;
    const std::size_t n_blocks = (nd + kBlock - 1) / kBlock;

    // Expected feature counts from expected move counts n(t) (a callable t -> n).
    auto accumulate = [&](auto&& moves, Eigen::VectorXd& expected) {
        expected.setZero();
        for (std::size_t t = 0; t < nt; ++t) {
            const double c = moves(t);
            if (c == 0) continue;
            for (std::size_t j = 0; j < m_features.edge_columns.size(); ++j)
                expected[m_features.edge_columns[j]] +=
                    c * fe(targets[t], static_cast<Eigen::Index>(j));
            for (std::size_t j = 0; j < m_features.transition_columns.size(); ++j)
                expected[m_features.transition_columns[j]] +=
                    c * ft(t, static_cast<Eigen::Index>(j));
        }
    };

#pragma omp parallel num_threads(n_threads)
    {
        std::unique_ptr<DestinationSolver> solver;  // made on first need
        Eigen::VectorXd expected(k);
        Eigen::MatrixXd rhs, z_block, y_block;
#pragma omp for schedule(dynamic, 1)
        for (std::size_t b = 0; b < n_blocks; ++b) {
            const std::size_t first = b * kBlock, last = std::min(nd, first + kBlock);
            const auto cols = static_cast<Eigen::Index>(last - first);
            if (factorised) {
                rhs.setZero(n, cols);
                for (std::size_t i = first; i < last; ++i)
                    rhs(m_destinations[i].edge, static_cast<Eigen::Index>(i - first)) = 1;
                z_block = lu.solve(rhs);
                rhs.setZero();
                for (std::size_t i = first; i < last; ++i) {
                    const auto c = static_cast<Eigen::Index>(i - first);
                    const Destination& dest = m_destinations[i];
                    const double gdd = z_block(dest.edge, c);
                    bool ok = std::isfinite(gdd) && gdd >= 1 - 1e-9;
                    for (const auto& [o, count] : dest.origins) {
                        const double z = z_block(o, c) / gdd;
                        ok = ok && std::isfinite(z) && z >= kSmallestSafeZ;
                        if (ok) rhs(o, c) += count / z;
                    }
                    if (!ok) {
                        scaled[i] = 1;
                        rhs.col(c).setZero();
                        continue;
                    }
                    z_block.col(c) /= gdd;
                    rhs(dest.edge, c) -= static_cast<double>(dest.trips);
                }
                y_block = lu_t.solve(rhs);
            } else {
                for (std::size_t i = first; i < last; ++i) scaled[i] = 1;
            }
            for (std::size_t i = first; i < last; ++i) {
                const Destination& dest = m_destinations[i];
                const auto c = static_cast<Eigen::Index>(i - first);
                double value = theta.dot(dest.observed);
                if (!scaled[i]) {
                    const auto z = z_block.col(c);
                    const auto y = y_block.col(c);
                    for (const auto& [o, count] : dest.origins) value += count * std::log(z[o]);
                    accumulate(
                        [&](std::size_t t) {
                            const auto from = sources[t];
                            return from == dest.edge ? 0.0 : y[from] * m[t] * z[targets[t]];
                        },
                        expected);
                } else {
                    if (!solver) solver = std::make_unique<DestinationSolver>(m_graph);
                    if (solver->backward(edge_cost, transition_cost, dest.edge, options) !=
                            PassStatus::converged ||
                        solver->forward(dest.origins, options) != PassStatus::converged) {
                        diverged[i] = 1;
                        continue;
                    }
                    for (const auto& [o, count] : dest.origins) value += count * solver->log_z(o);
                    const auto& moves = solver->expected_moves();
                    accumulate([&](std::size_t t) { return moves[t]; }, expected);
                }
                nll[i] = value;
                grad.col(static_cast<Eigen::Index>(i)) = dest.observed - expected;
            }
        }
    }
    Evaluation result;
    result.trips = m_num_trips;
    result.gradient = Eigen::VectorXd::Zero(k);
    if (factorised) {
        result.factor_nonzeros =
            static_cast<std::size_t>(lu.nnzL() + lu.nnzU() + lu_t.nnzL() + lu_t.nnzU());
        result.solve_blocks = n_blocks;
    }
    for (std::size_t i = 0; i < nd; ++i) {  // fixed order: same sums for any thread count
        result.scaled_destinations += scaled[i];
        if (diverged[i]) {
            result.diverged = true;
            continue;
        }
        result.nll += nll[i];
        result.gradient += grad.col(static_cast<Eigen::Index>(i));
    }
    if (result.diverged) result.nll = kInf;
    return result;
}

}  // namespace routepref::maxent
