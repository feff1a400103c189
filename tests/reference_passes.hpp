#pragma once
// An independent oracle for the MaxEnt passes, written the way ../shared/bench/ref_maxent.py
// does them and sharing no code with maxent/: per destination d, a reverse Dijkstra gives
// pot[k] = cheapest cost k -> d; with z = exp(-pot) w every scaled weight
// exp(-(c + pot[a] - pot[k])) is <= 1, so the scaled absorbing system (I - M~_d) w = e_d and
// its transpose are solved in plain doubles (Eigen's SparseLU, one factorisation per
// destination and direction) without underflow at any trip length. Pivots stay on the
// diagonal: I - M~ is an M-matrix, and partial pivoting (which would pick the -1 of a
// shortest-path move over a diagonal of 1 - small) loses digits to cancellation.
#include <Eigen/Sparse>
#include <Eigen/SparseLU>
#include <cmath>
#include <limits>
#include <queue>
#include <vector>

#include "graph/features.hpp"
#include "graph/road_graph.hpp"

namespace routepref::testing {

struct ReferencePasses {
    std::vector<double> log_z;  // log Z(k, d) per edge k; -inf where d is unreachable
    Eigen::VectorXd expected;   // expected feature counts of the trips from `origins` to d
};

inline ReferencePasses reference_passes(const graph::RoadGraph& g, const graph::FeatureMatrices& f,
                                        const Eigen::VectorXd& theta,
                                        const std::vector<std::uint32_t>& origins,
                                        std::uint32_t d) {
    constexpr double inf = std::numeric_limits<double>::infinity();
    Eigen::VectorXd ec, tc;
    graph::costs(f, theta, ec, tc);
    const std::size_t n = g.num_edges(), nt = g.num_transitions();
    const auto targets = g.transition_targets();
    std::vector<std::uint32_t> source(nt);
    for (std::uint32_t k = 0; k < n; ++k)
        for (auto t = g.first_out()[k]; t < g.first_out()[k + 1]; ++t) source[t] = k;
    // reverse Dijkstra; the destination absorbs (no moves out of it)
    std::vector<double> pot(n, inf);
    using Item = std::pair<double, std::uint32_t>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
    pot[d] = 0;
    queue.emplace(0.0, d);
    while (!queue.empty()) {
        const auto [p, a] = queue.top();
        queue.pop();
        if (p > pot[a]) continue;
        for (auto i = g.first_in()[a]; i < g.first_in()[a + 1]; ++i) {
            const auto t = g.in_transitions()[i];
            const auto k = source[t];
            if (k == d) continue;
            const double c = p + tc[t] + ec[a];
            if (c < pot[k]) pot[k] = c, queue.emplace(c, k);
        }
    }
    // scaled absorbing system over the edges that reach d
    std::vector<int> index(n, -1);
    int m = 0;
    for (std::uint32_t k = 0; k < n; ++k)
        if (pot[k] < inf) index[k] = m++;
    std::vector<Eigen::Triplet<double>> entries;
    std::vector<double> scaled(nt, 0.0);
    for (int i = 0; i < m; ++i) entries.emplace_back(i, i, 1.0);
    for (std::size_t t = 0; t < nt; ++t) {
        const auto k = source[t], a = targets[t];
        if (k == d || index[k] < 0 || index[a] < 0) continue;
        scaled[t] = std::exp(-(tc[t] + ec[a] + pot[a] - pot[k]));
        entries.emplace_back(index[k], index[a], -scaled[t]);
    }
    Eigen::SparseMatrix<double> a(m, m);
    a.setFromTriplets(entries.begin(), entries.end());
    Eigen::SparseLU<Eigen::SparseMatrix<double>> lu;
    lu.setPivotThreshold(0.0);
    lu.compute(a);
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(m);
    rhs[index[d]] = 1;
    const Eigen::VectorXd w = lu.solve(rhs);
    ReferencePasses out;
    out.log_z.assign(n, -inf);
    for (std::uint32_t k = 0; k < n; ++k)
        if (index[k] >= 0) out.log_z[k] = std::log(w[index[k]]) - pot[k];
    // forward: scaled visits y^ = (I - M~_d)^-T (e_o / w_o); n(k, a) = y^_k M~_ka w_a
    Eigen::SparseMatrix<double> at = a.transpose();
    Eigen::SparseLU<Eigen::SparseMatrix<double>> lu_t;
    lu_t.setPivotThreshold(0.0);
    lu_t.compute(at);
    rhs.setZero();
    for (auto o : origins) rhs[index[o]] += 1.0 / w[index[o]];
    const Eigen::VectorXd y = lu_t.solve(rhs);
    out.expected = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(f.size()));
    for (std::size_t t = 0; t < nt; ++t) {
        if (scaled[t] == 0) continue;
        const double moves = y[index[source[t]]] * scaled[t] * w[index[targets[t]]];
        for (std::size_t c = 0; c < f.edge_columns.size(); ++c)
            out.expected[f.edge_columns[c]] +=
                moves * f.edge(targets[t], static_cast<Eigen::Index>(c));
        for (std::size_t c = 0; c < f.transition_columns.size(); ++c)
            out.expected[f.transition_columns[c]] +=
                moves * f.transition(t, static_cast<Eigen::Index>(c));
    }
    return out;
}

}  // namespace routepref::testing
