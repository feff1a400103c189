#include "maxent/path_sums.hpp"

#include <Eigen/Sparse>
#include <Eigen/SparseLU>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace routepref::maxent {

PathSums::PathSums(const graph::RoadGraph& graph, const Eigen::VectorXd& edge_cost,
                   const Eigen::VectorXd& transition_cost, const std::vector<char>* active) {
    if ((edge_cost.array() < 0).any() || (transition_cost.array() < 0).any())
        throw std::invalid_argument("negative costs: weights must keep every cost >= 0");
    const auto n = static_cast<Eigen::Index>(graph.num_edges());
    const std::size_t nt = graph.num_transitions();
    const auto targets = graph.transition_targets();
    using Real = long double;
    using Matrix = Eigen::SparseMatrix<Real>;
    std::vector<Eigen::Triplet<Real>> entries;
    entries.reserve(static_cast<std::size_t>(n) + nt);
    for (Eigen::Index e = 0; e < n; ++e) entries.emplace_back(e, e, Real(1));
    m_weight.assign(nt, Real(0));
    for (std::size_t t = 0; t < nt; ++t) {
        const auto k = graph.transition_sources()[t];
        if (active && !((*active)[k] && (*active)[targets[t]])) continue;  // weight 0
        m_weight[t] = std::exp(
            -(static_cast<Real>(transition_cost[t]) + static_cast<Real>(edge_cost[targets[t]])));
        entries.emplace_back(k, targets[t], -m_weight[t]);
    }
    Matrix a(n, n);
    a.setFromTriplets(entries.begin(), entries.end());  // sums a self-loop into the diagonal

    Eigen::SparseLU<Matrix, Eigen::COLAMDOrdering<int>> lu;
    lu.setPivotThreshold(Real(0));  // diagonal pivots (Eigen takes any nonzero diagonal)
    lu.isSymmetric(true);           // road graphs are structurally near-symmetric
    lu.compute(a);
    if (lu.info() != Eigen::Success) return;  // an exactly zero pivot: singular
    // Diagonal pivoting means one symmetric permutation: row i went where column i went.
    const auto& pr = lu.rowsPermutation().indices();
    const auto& pc = lu.colsPermutation().indices();
    if (!(pr == pc)) return;  // a zero diagonal forced an off-diagonal pivot: not an M-matrix
    m_position.assign(pc.data(), pc.data() + n);

    // Copy the factors out of Eigen's supernodal storage. Column j of the supernodal L holds
    // the rows of j's supernode: rows above j are U's part inside the supernode's diagonal
    // block, row j is U's diagonal, rows below are L. U's remaining entries are in matrixU's
    // sparse part.
    const auto& l_store = lu.matrixL().m_mapL;
    const auto& u_store = lu.matrixU().m_mapU;
    using LIterator = std::decay_t<decltype(l_store)>::InnerIterator;
    using UIterator = std::decay_t<decltype(u_store)>::InnerIterator;
    std::vector<Real> diag(static_cast<std::size_t>(n), Real(0));
    m_l_start.assign(1, 0);
    m_u_start.assign(1, 0);
    bool positive = true;
    for (Eigen::Index j = 0; j < n; ++j) {
        for (LIterator it(l_store, j); it; ++it) {
            const auto r = it.index();
            const Real v = it.value();
            if (r > j) {
                m_l_row.push_back(static_cast<std::uint32_t>(r));
                m_long.l.push_back(v);
            } else if (r == j) {
                diag[static_cast<std::size_t>(j)] = v;
            } else {
                m_u_row.push_back(static_cast<std::uint32_t>(r));
                m_long.u.push_back(v);
            }
        }
        for (UIterator it(u_store, j); it; ++it) {
            m_u_row.push_back(static_cast<std::uint32_t>(it.index()));
            m_long.u.push_back(it.value());
        }
        m_l_start.push_back(static_cast<std::uint32_t>(m_l_row.size()));
        m_u_start.push_back(static_cast<std::uint32_t>(m_u_row.size()));
        const Real d = diag[static_cast<std::size_t>(j)];
        positive = positive && d > 0 && std::isfinite(d);
    }
    m_convergent = positive;
    auto complete = [](const std::vector<Real>& v) {
        return std::all_of(v.begin(), v.end(),
                           [](Real x) { return x == 0 || std::abs(x) >= 1e-300L; });
    };
    m_double_complete = complete(m_long.l) && complete(m_long.u);
    m_double.l.assign(m_long.l.begin(), m_long.l.end());
    m_double.u.assign(m_long.u.begin(), m_long.u.end());
    m_long.inverse_diag.resize(diag.size());
    for (std::size_t j = 0; j < diag.size(); ++j) m_long.inverse_diag[j] = 1 / diag[j];
    m_double.inverse_diag.assign(m_long.inverse_diag.begin(), m_long.inverse_diag.end());
}

template <>
const PathSums::Values<long double>& PathSums::values<long double>() const {
    return m_long;
}
template <>
const PathSums::Values<double>& PathSums::values<double>() const {
    return m_double;
}

namespace {

// The triangular solves on compressed columns, in place on a block of W columns (row-major).
// L is unit lower, U upper with its diagonal apart; both in elimination positions. Each kernel
// copies the row it is working on into locals first: rows of the same block may alias, and
// through memory every update would wait for the last store.
using Index = std::vector<std::uint32_t>;

// Column-oriented ("axpy") substitution: L x = b going forward (unit diagonal: no pivots
// given), U x = b going backward (each x_j scaled by U's inverted pivot when it is final).
// Direction and scaling are template arguments, so the inner loops carry no branch. Only
// positions from `limit` on are visited: forward, the ones before are known to be zero;
// backward, the ones below are not wanted.
template <std::size_t W, bool Forward, bool Scaled, typename S>
void substitute_columns(const Index& start, const Index& row, const std::vector<S>& value,
                        const std::vector<S>& inverse_diag, S* x, std::size_t n,
                        std::size_t limit = 0) {
    for (std::size_t i = 0; i < n - limit; ++i) {
        const std::size_t j = Forward ? limit + i : n - 1 - i;
        S xj[W];
        bool zero = true;  // right-hand sides are sparse: many columns stay zero
        for (std::size_t c = 0; c < W; ++c) {
            if constexpr (Scaled) x[j * W + c] *= inverse_diag[j];
            xj[c] = x[j * W + c];
            zero = zero && xj[c] == 0;
        }
        if (zero) continue;
        for (auto p = start[j]; p < start[j + 1]; ++p) {
            S* xi = x + std::size_t{row[p]} * W;
            const S v = value[p];
            for (std::size_t c = 0; c < W; ++c) xi[c] -= v * xj[c];
        }
    }
}

// Row-oriented ("dot") substitution with the transposed factors: column j of U is row j of
// U^T (U^T x = b going forward, then scaled by the inverted pivot), column j of L is row j of
// L^T (L^T x = b going backward, unit diagonal).
template <std::size_t W, bool Forward, bool Scaled, typename S>
void substitute_rows(const Index& start, const Index& row, const std::vector<S>& value,
                     const std::vector<S>& inverse_diag, S* x, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) {
        const std::size_t j = Forward ? i : n - 1 - i;
        S acc[W];
        for (std::size_t c = 0; c < W; ++c) acc[c] = x[j * W + c];
        for (auto p = start[j]; p < start[j + 1]; ++p) {
            const S* xi = x + std::size_t{row[p]} * W;
            const S v = value[p];
            for (std::size_t c = 0; c < W; ++c) acc[c] -= v * xi[c];
        }
        for (std::size_t c = 0; c < W; ++c) {
            if constexpr (Scaled) acc[c] *= inverse_diag[j];
            x[j * W + c] = acc[c];
        }
    }
}

// Rows of `x` in elimination order, padded to W columns, in a buffer reused by the thread.
template <std::size_t W, typename S>
std::vector<S>& gather(const Index& position, const BasicBlock<S>& x) {
    thread_local std::vector<S> out;
    out.resize(x.rows() * W);
    const std::size_t w = x.width();
    for (std::size_t i = 0; i < x.rows(); ++i) {
        S* to = out.data() + std::size_t{position[i]} * W;
        std::copy(x.row(i), x.row(i) + w, to);
        std::fill(to + w, to + W, S(0));
    }
    return out;
}

template <std::size_t W, typename S>
void scatter(const Index& position, const std::vector<S>& from, BasicBlock<S>& x) {
    for (std::size_t i = 0; i < x.rows(); ++i) {
        const S* r = from.data() + std::size_t{position[i]} * W;
        std::copy(r, r + x.width(), x.row(i));
    }
}

// Blocks are solved W columns at a time, W fixed at compile time (1, 2 or 8).
template <typename S, typename Solve>
void by_width(BasicBlock<S>& x, const Index& position, Solve&& solve) {
    const std::size_t n = x.rows();
    auto run = [&]<std::size_t W>(std::integral_constant<std::size_t, W>) {
        auto& work = gather<W>(position, x);
        solve(std::integral_constant<std::size_t, W>{}, work.data(), n);
        scatter<W>(position, work, x);
    };
    if (x.width() == 1)
        run(std::integral_constant<std::size_t, 1>{});
    else if (x.width() == 2)
        run(std::integral_constant<std::size_t, 2>{});
    else if (x.width() <= 8)
        run(std::integral_constant<std::size_t, 8>{});
    else
        throw std::invalid_argument("PathSums: blocks of at most 8 columns");
}

}  // namespace

// P A P^T = L U, so A^-1 = P^T U^-1 L^-1 P and A^-T = P^T L^-T U^-T P.
template <typename S>
void PathSums::solve(BasicBlock<S>& x) const {
    const auto& v = values<S>();
    by_width(
        x, m_position,
        [&]<std::size_t W>(std::integral_constant<std::size_t, W>, S* work, std::size_t n) {
            substitute_columns<W, true, false>(m_l_start, m_l_row, v.l, v.inverse_diag, work, n);
            substitute_columns<W, false, true>(m_u_start, m_u_row, v.u, v.inverse_diag, work, n);
        });
}

template <typename S>
void PathSums::solve_transposed(BasicBlock<S>& x) const {
    const auto& v = values<S>();
    by_width(x, m_position,
             [&]<std::size_t W>(std::integral_constant<std::size_t, W>, S* work, std::size_t n) {
                 substitute_rows<W, true, true>(m_u_start, m_u_row, v.u, v.inverse_diag, work, n);
                 substitute_rows<W, false, false>(m_l_start, m_l_row, v.l, v.inverse_diag, work, n);
             });
}

template <typename S>
std::pair<S, S> PathSums::from_and_to(graph::EdgeIndex from, graph::EdgeIndex to, S s) const {
    // L z = s e_to is zero above to's position; U x = z is needed only down to the lower of
    // the two positions. Values are those of solve(), to the bit: the same updates in the
    // same order, minus the ones that only touch zeros or unwanted rows.
    const auto& v = values<S>();
    const std::size_t n = m_position.size(), f = m_position[from.value()],
                      t = m_position[to.value()];
    thread_local std::vector<S> work;
    work.assign(n, S(0));
    work[t] = s;
    substitute_columns<1, true, false>(m_l_start, m_l_row, v.l, v.inverse_diag, work.data(), n, t);
    substitute_columns<1, false, true>(m_u_start, m_u_row, v.u, v.inverse_diag, work.data(), n,
                                       std::min(f, t));
    return {work[f], work[t]};
}

template void PathSums::solve(BasicBlock<double>&) const;
template void PathSums::solve(BasicBlock<long double>&) const;
template void PathSums::solve_transposed(BasicBlock<double>&) const;
template void PathSums::solve_transposed(BasicBlock<long double>&) const;
template std::pair<double, double> PathSums::from_and_to(graph::EdgeIndex, graph::EdgeIndex,
                                                         double) const;
template std::pair<long double, long double> PathSums::from_and_to(graph::EdgeIndex,
                                                                   graph::EdgeIndex,
                                                                   long double) const;

}  // namespace routepref::maxent
