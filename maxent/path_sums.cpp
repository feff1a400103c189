#include "maxent/path_sums.hpp"

#include <Eigen/OrderingMethods>
#include <Eigen/Sparse>
#include <algorithm>
#include <bit>
#include <cmath>
#include <iostream>
#include <mutex>
#include <stdexcept>

// After <iostream>: Eigen's METIS header uses std::cerr without including it.
#include <Eigen/MetisSupport>

namespace routepref::maxent {

namespace {

using Pattern = Eigen::SparseMatrix<double>;
using Permutation = Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int>;

// COLAMD orders the columns for an LU of A (Eigen's wrapper gives each column's position).
std::vector<std::uint32_t> colamd(const Pattern& a) {
    Permutation perm;
    Eigen::COLAMDOrdering<int>()(a, perm);
    return {perm.indices().data(), perm.indices().data() + perm.size()};
}

// METIS's nested dissection of A + A^T. Eigen's wrapper gives the edge at each position (the
// inverse permutation, as its Cholesky solvers use it): inverted here.
std::vector<std::uint32_t> nested_dissection(const Pattern& a) {
    Permutation at;
    Eigen::MetisOrdering<int>()(a, at);
    std::vector<std::uint32_t> position(static_cast<std::size_t>(at.size()));
    for (std::size_t j = 0; j < position.size(); ++j)
        position[static_cast<std::size_t>(at.indices()[static_cast<Eigen::Index>(j)])] =
            static_cast<std::uint32_t>(j);
    return position;
}

}  // namespace

void FactorPattern::structure(std::vector<std::uint32_t> position) {
    const std::size_t n = m_graph.num_edges();
    const auto sources = m_graph.transition_sources();
    m_position = std::move(position);
    // The moves of column j of P A P^T (a self-loop's on the diagonal).
    std::vector<std::uint32_t> edge_at(n);
    for (std::size_t e = 0; e < n; ++e) edge_at[m_position[e]] = static_cast<std::uint32_t>(e);
    const auto first_in = m_graph.first_in(), in = m_graph.in_transitions();
    m_a_start.assign(1, 0), m_a_row.clear(), m_a_transition.clear();
    for (std::size_t j = 0; j < n; ++j) {
        const auto e = edge_at[j];
        for (auto i = first_in[e]; i < first_in[e + 1]; ++i) {
            const auto t = in[i];
            if (!m_active_moves[t]) continue;
            m_a_row.push_back(m_position[sources[t]]);
            m_a_transition.push_back(t);
        }
        m_a_start.push_back(static_cast<std::uint32_t>(m_a_row.size()));
    }

    // The fill pattern, column by column: with diagonal pivots, the rows of column j of L and
    // U are the rows reachable from A(:, j)'s through the columns of L already made (each row
    // i < j of the column leads on to L(:, i)'s rows).
    std::vector<std::uint32_t> mark(n, UINT32_MAX), stack, rows;
    m_l_start.assign(1, 0), m_l_row.clear();
    m_u_start.assign(1, 0), m_u_row.clear();
    for (std::uint32_t j = 0; j < n; ++j) {
        rows.clear();
        mark[j] = j;
        for (auto p = m_a_start[j]; p < m_a_start[j + 1]; ++p)
            if (const auto r = m_a_row[p]; mark[r] != j) mark[r] = j, stack.push_back(r);
        while (!stack.empty()) {
            const auto i = stack.back();
            stack.pop_back();
            rows.push_back(i);
            if (i > j) continue;
            for (auto p = m_l_start[i]; p < m_l_start[i + 1]; ++p)
                if (const auto r = m_l_row[p]; mark[r] != j) mark[r] = j, stack.push_back(r);
        }
        std::sort(rows.begin(), rows.end());
        const auto split = std::lower_bound(rows.begin(), rows.end(), j);
        m_u_row.insert(m_u_row.end(), rows.begin(), split);
        m_l_row.insert(m_l_row.end(), split, rows.end());
        m_l_start.push_back(static_cast<std::uint32_t>(m_l_row.size()));
        m_u_start.push_back(static_cast<std::uint32_t>(m_u_row.size()));
    }
}

FactorPattern::FactorPattern(const graph::RoadGraph& graph, const std::vector<char>* active,
                             Ordering ordering)
    : m_graph(graph) {
    const std::size_t n = graph.num_edges(), nt = graph.num_transitions();
    const auto sources = graph.transition_sources(), targets = graph.transition_targets();
    m_active_moves.assign(nt, 1);
    if (active)
        for (std::size_t t = 0; t < nt; ++t)
            m_active_moves[t] = (*active)[sources[t]] && (*active)[targets[t]];

    // The pattern of I - M: column a holds the moves into a.
    std::vector<Eigen::Triplet<double>> entries;
    entries.reserve(n + nt);
    for (std::size_t e = 0; e < n; ++e) entries.emplace_back(e, e, 1.0);
    for (std::size_t t = 0; t < nt; ++t)
        if (m_active_moves[t]) entries.emplace_back(sources[t], targets[t], 1.0);
    Pattern a(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(n));
    a.setFromTriplets(entries.begin(), entries.end());
    a.makeCompressed();

    // Neither ordering wins everywhere (docs/model.md): COLAMD on street networks (Porto: 6.0
    // factor entries per edge against 6.5), nested dissection on grids (100 x 100: 46 against
    // 85). With `fewest_entries` both are worked out and the sparser kept: the patterns cost
    // far less than the evaluations that reuse them.
    if (ordering != Ordering::nested_dissection) {
        structure(colamd(a));
        m_ordering = Ordering::colamd;
    }
    if (ordering == Ordering::colamd || n < 2) return;  // METIS wants two vertices at least
    if (ordering == Ordering::nested_dissection) {
        structure(nested_dissection(a));
        m_ordering = Ordering::nested_dissection;
        return;
    }
    FactorPattern other(graph, active, Ordering::nested_dissection);
    if (other.factor_entries() < factor_entries()) {
        m_position = std::move(other.m_position);
        m_a_start = std::move(other.m_a_start), m_a_row = std::move(other.m_a_row);
        m_a_transition = std::move(other.m_a_transition);
        m_l_start = std::move(other.m_l_start), m_l_row = std::move(other.m_l_row);
        m_u_start = std::move(other.m_u_start), m_u_row = std::move(other.m_u_row);
        m_ordering = Ordering::nested_dissection;
    }
}

namespace {

// Entries at or above this are far from a double's floor (and from its subnormals).
constexpr double kFloor = 1e-290;

// The patterns the numeric factorisation walks (FactorPattern's, which PathSums may read).
struct FactorPatternView {
    const std::vector<std::uint32_t>&a_start, &a_row, &a_transition, &l_start, &l_row, &u_start,
        &u_row;
};

enum class Factorisation {
    not_convergent,  // a pivot is not positive: I - M is not a nonsingular M-matrix
    complete,        // every pivot positive, every entry of the factors at or above kFloor
    incomplete,      // every pivot positive, some entry below kFloor (or not finite)
};

// Left-looking LU without pivoting on the fixed pattern: column j of A scattered into x, then
// each U(k, j), k < j in increasing order, is final and subtracts k's column of L. Every entry
// of x that the updates touch is in the pattern, so x is cleared over it.
template <typename Real, typename Values>
Factorisation factorise(const FactorPatternView& pat, const std::vector<Real>& weight, Values& v) {
    const std::size_t n = pat.a_start.size() - 1;
    v.l.resize(pat.l_row.size());
    v.u.resize(pat.u_row.size());
    v.inverse_diag.resize(n);
    std::vector<Real> x(n, Real(0));
    bool complete = true;
    auto in_range = [](Real y) { return std::abs(y) >= Real(kFloor) && std::isfinite(y); };
    for (std::size_t j = 0; j < n; ++j) {
        x[j] = 1;
        for (auto p = pat.a_start[j]; p < pat.a_start[j + 1]; ++p)
            x[pat.a_row[p]] -= weight[pat.a_transition[p]];
        for (auto p = pat.u_start[j]; p < pat.u_start[j + 1]; ++p) {
            const auto k = pat.u_row[p];
            const Real xk = x[k];
            v.u[p] = xk;
            x[k] = 0;
            complete = complete && in_range(xk);
            if (xk == 0) continue;
            for (auto q = pat.l_start[k]; q < pat.l_start[k + 1]; ++q)
                x[pat.l_row[q]] -= v.l[q] * xk;
        }
        const Real d = x[j];
        x[j] = 0;
        if (!(d > 0) || !std::isfinite(d)) return Factorisation::not_convergent;
        const Real inv = 1 / d;
        v.inverse_diag[j] = inv;
        complete = complete && in_range(d) && in_range(inv);
        for (auto q = pat.l_start[j]; q < pat.l_start[j + 1]; ++q) {
            const Real l = x[pat.l_row[q]] * inv;
            v.l[q] = l;
            x[pat.l_row[q]] = 0;
            complete = complete && in_range(l);
        }
    }
    return complete ? Factorisation::complete : Factorisation::incomplete;
}

}  // namespace

PathSums::PathSums(const graph::RoadGraph& graph, const Eigen::VectorXd& edge_cost,
                   const Eigen::VectorXd& transition_cost, const std::vector<char>* active)
    : PathSums(std::make_shared<const FactorPattern>(graph, active), edge_cost, transition_cost) {}

PathSums::PathSums(std::shared_ptr<const FactorPattern> pattern, const Eigen::VectorXd& edge_cost,
                   const Eigen::VectorXd& transition_cost)
    : m_pattern(std::move(pattern)) {
    if ((edge_cost.array() < 0).any() || (transition_cost.array() < 0).any())
        throw std::invalid_argument("negative costs: weights must keep every cost >= 0");
    const auto& structure = *m_pattern;
    const auto& graph = structure.graph();
    const FactorPatternView pat{structure.m_a_start, structure.m_a_row, structure.m_a_transition,
                                structure.m_l_start, structure.m_l_row, structure.m_u_start,
                                structure.m_u_row};
    const std::size_t nt = graph.num_transitions();
    const auto targets = graph.transition_targets();
    using Real = long double;
    m_weight.assign(nt, Real(0));
    for (std::size_t t = 0; t < nt; ++t)
        if (structure.m_active_moves[t])
            m_weight[t] = std::exp(-(static_cast<Real>(transition_cost[t]) +
                                     static_cast<Real>(edge_cost[targets[t]])));

    // Doubles first: three to four times faster than x87's long doubles, and exact whenever no
    // weight and no factor entry comes near the double range's floor (below, a fill entry is
    // a sum of same-signed terms, so what a double loses is only what falls below 1e-308).
    // Where one does (long trips on a large network, a weight vector far out), the factors
    // are made again in long double, as the solves' Extended and long double copies need them;
    // so is a pivot that is not positive in doubles, which long double may still find positive
    // at the edge of the convergent region (the verdict is then long double's).
    m_weight_double.assign(m_weight.begin(), m_weight.end());
    const bool weights_in_range =
        std::all_of(m_weight.begin(), m_weight.end(), [](Real w) { return w == 0 || w >= kFloor; });
    if (weights_in_range) {
        if (factorise(pat, m_weight_double, m_double) == Factorisation::complete) {
            m_convergent = true;
            m_double_complete = true;
            m_long.l.assign(m_double.l.begin(), m_double.l.end());
            m_long.u.assign(m_double.u.begin(), m_double.u.end());
            m_long.inverse_diag.assign(m_double.inverse_diag.begin(), m_double.inverse_diag.end());
            return;
        }
    }
    auto& v = m_long;
    if (factorise(pat, m_weight, v) == Factorisation::not_convergent) return;
    m_convergent = true;
    auto complete = [](const std::vector<Real>& values) {
        return std::all_of(values.begin(), values.end(),
                           [](Real y) { return y == 0 || std::abs(y) >= 1e-300L; });
    };
    m_double_complete = complete(v.l) && complete(v.u);
    m_double.l.assign(v.l.begin(), v.l.end());
    m_double.u.assign(v.u.begin(), v.u.end());
    m_double.inverse_diag.assign(v.inverse_diag.begin(), v.inverse_diag.end());
}

template <typename S>
Factors<S> PathSums::factors() const {
    const auto& p = *m_pattern;
    const Values<S>* v = nullptr;
    if constexpr (std::is_same_v<S, double>)
        v = &m_double;
    else if constexpr (std::is_same_v<S, long double>)
        v = &m_long;
    else
        v = &extended().values;
    return {p.m_position, p.m_l_start, p.m_l_row, p.m_u_start,
            p.m_u_row,    v->l,        v->u,      v->inverse_diag};
}

// Made on first need, once, whichever thread asks first: most evaluations (short trips) never
// solve in Extended, and the copy is 16 bytes per factor entry.
const PathSums::ExtendedCopy& PathSums::extended() const {
    std::call_once(m_extended_once, [this] {
        auto& x = m_extended;
        x.values.l.assign(m_long.l.begin(), m_long.l.end());
        x.values.u.assign(m_long.u.begin(), m_long.u.end());
        x.values.inverse_diag.assign(m_long.inverse_diag.begin(), m_long.inverse_diag.end());
        x.weights.assign(m_weight.begin(), m_weight.end());
    });
    return m_extended;
}

template Factors<double> PathSums::factors() const;
template Factors<long double> PathSums::factors() const;
template Factors<Extended> PathSums::factors() const;

bool has_avx2() {
#if defined(__x86_64__)
    static const bool yes = __builtin_cpu_supports("avx2");
    return yes;
#else
    return false;
#endif
}

template <typename S>
void PathSums::solve(BasicBlock<S>& x) const {
    has_avx2() ? avx2::solve(factors<S>(), x) : baseline::solve(factors<S>(), x);
}

template <typename S>
void PathSums::solve_transposed(BasicBlock<S>& x) const {
    has_avx2() ? avx2::solve_transposed(factors<S>(), x)
               : baseline::solve_transposed(factors<S>(), x);
}

template <typename S>
std::pair<S, S> PathSums::from_and_to(graph::EdgeIndex from, graph::EdgeIndex to, S s) const {
    return has_avx2() ? avx2::from_and_to(factors<S>(), from.value(), to.value(), s)
                      : baseline::from_and_to(factors<S>(), from.value(), to.value(), s);
}

template <typename S>
void PathSums::move_flows(const BasicBlock<S>& y, const BasicBlock<S>& z,
                          std::vector<double>& out) const {
    const auto& graph = m_pattern->graph();
    const std::vector<S>* w = nullptr;
    if constexpr (std::is_same_v<S, double>)
        w = &m_weight_double;
    else
        w = &extended().weights;
    out.resize(w->size());
    const auto* sources = graph.transition_sources().data();
    const auto* targets = graph.transition_targets().data();
    has_avx2() ? avx2::move_flows(y, z, sources, targets, *w, out.data())
               : baseline::move_flows(y, z, sources, targets, *w, out.data());
}

template void PathSums::move_flows(const BasicBlock<double>&, const BasicBlock<double>&,
                                   std::vector<double>&) const;
template void PathSums::move_flows(const BasicBlock<Extended>&, const BasicBlock<Extended>&,
                                   std::vector<double>&) const;
template void PathSums::solve(BasicBlock<double>&) const;
template void PathSums::solve(BasicBlock<long double>&) const;
template void PathSums::solve(BasicBlock<Extended>&) const;
template void PathSums::solve_transposed(BasicBlock<double>&) const;
template void PathSums::solve_transposed(BasicBlock<long double>&) const;
template void PathSums::solve_transposed(BasicBlock<Extended>&) const;
template std::pair<double, double> PathSums::from_and_to(graph::EdgeIndex, graph::EdgeIndex,
                                                         double) const;
template std::pair<long double, long double> PathSums::from_and_to(graph::EdgeIndex,
                                                                   graph::EdgeIndex,
                                                                   long double) const;

}  // namespace routepref::maxent
