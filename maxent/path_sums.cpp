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

    // U by rows as well, for the solves with U^T that start from one edge (path_sums.hpp):
    // row i's columns in increasing order, with each entry's place in the columns.
    m_ur_start.assign(n + 1, 0);
    for (const auto i : m_u_row) ++m_ur_start[i + 1];
    for (std::size_t i = 0; i < n; ++i) m_ur_start[i + 1] += m_ur_start[i];
    m_ur_col.resize(m_u_row.size());
    m_ur_entry.resize(m_u_row.size());
    std::vector<std::uint32_t> next(m_ur_start.begin(), m_ur_start.end() - 1);
    for (std::uint32_t j = 0; j < n; ++j)
        for (auto p = m_u_start[j]; p < m_u_start[j + 1]; ++p) {
            const auto at = next[m_u_row[p]]++;
            m_ur_col[at] = j;
            m_ur_entry[at] = p;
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
        m_ur_start = std::move(other.m_ur_start), m_ur_col = std::move(other.m_ur_col);
        m_ur_entry = std::move(other.m_ur_entry);
        m_ordering = Ordering::nested_dissection;
    }
}

namespace {

// Entries at or above this are far from a double's floor (and from its subnormals).
constexpr double kFloor = 1e-290;

}  // namespace

// Left-looking LU without pivoting on the fixed pattern: column j of A scattered into x, then
// each U(k, j), k < j in increasing order, is final and subtracts k's column of L. Every entry
// of x that the updates touch is in the pattern, so x is cleared over it.
template <typename Real>
PathSums::Factorisation PathSums::factorise(const std::vector<Real>& weight,
                                            Values<Real>& v) const {
    const auto& pat = *m_pattern;
    const std::size_t n = pat.m_position.size();
    v.l.resize(pat.m_l_row.size());
    v.u.resize(pat.m_u_row.size());
    v.inverse_diag.resize(n);
    v.pivot.resize(n);
    std::vector<Real> x(n, Real(0));
    bool complete = true;
    auto in_range = [](Real y) { return std::abs(y) >= Real(kFloor) && std::isfinite(y); };
    for (std::size_t j = 0; j < n; ++j) {
        x[j] = 1;
        for (auto p = pat.m_a_start[j]; p < pat.m_a_start[j + 1]; ++p)
            x[pat.m_a_row[p]] -= weight[pat.m_a_transition[p]];
        for (auto p = pat.m_u_start[j]; p < pat.m_u_start[j + 1]; ++p) {
            const auto k = pat.m_u_row[p];
            const Real xk = x[k];
            v.u[p] = xk;
            x[k] = 0;
            complete = complete && in_range(xk);
            if (xk == 0) continue;
            for (auto q = pat.m_l_start[k]; q < pat.m_l_start[k + 1]; ++q)
                x[pat.m_l_row[q]] -= v.l[q] * xk;
        }
        const Real d = x[j];
        x[j] = 0;
        if (!(d > 0) || !std::isfinite(d)) return Factorisation::not_convergent;
        const Real inv = 1 / d;
        v.inverse_diag[j] = inv;
        v.pivot[j] = d;
        complete = complete && in_range(d) && in_range(inv);
        for (auto q = pat.m_l_start[j]; q < pat.m_l_start[j + 1]; ++q) {
            const Real l = x[pat.m_l_row[q]] * inv;
            v.l[q] = l;
            x[pat.m_l_row[q]] = 0;
            complete = complete && in_range(l);
        }
    }
    return complete ? Factorisation::complete : Factorisation::incomplete;
}

PathSums::PathSums(const graph::RoadGraph& graph, const Eigen::VectorXd& edge_cost,
                   const Eigen::VectorXd& transition_cost, const std::vector<char>* active)
    : PathSums(std::make_shared<const FactorPattern>(graph, active), edge_cost, transition_cost) {}

PathSums::PathSums(std::shared_ptr<const FactorPattern> pattern, const Eigen::VectorXd& edge_cost,
                   const Eigen::VectorXd& transition_cost)
    : m_pattern(std::move(pattern)) {
    if ((edge_cost.array() < 0).any() || (transition_cost.array() < 0).any())
        throw std::invalid_argument("negative costs: weights must keep every cost >= 0");
    const auto& graph = m_pattern->graph();
    const std::size_t nt = graph.num_transitions();
    const auto targets = graph.transition_targets();
    using Real = long double;
    m_weight.assign(nt, Real(0));
    for (std::size_t t = 0; t < nt; ++t)
        if (m_pattern->m_active_moves[t])
            m_weight[t] = std::exp(-(static_cast<Real>(transition_cost[t]) +
                                     static_cast<Real>(edge_cost[targets[t]])));

    // Doubles: four times faster than x87's long doubles, and exact whenever no weight and no
    // factor entry comes near the double range's floor (a fill entry is a sum of same-signed
    // terms, so what a double loses is only what falls below 1e-308). Where one does (the fill
    // between far edges of a large network, a weight vector far out), the double factors are
    // incomplete: still exact for every trip whose Z stays far above the lost entries (see
    // likelihood.cpp), and the long double ones are made on first need (long_values()). A
    // pivot that is not positive in doubles is checked in long double, which may still find it
    // positive at the edge of the convergent region (the verdict is then long double's).
    m_weight_double.assign(m_weight.begin(), m_weight.end());
    const bool weights_in_range =
        std::all_of(m_weight.begin(), m_weight.end(), [](Real w) { return w == 0 || w >= kFloor; });
    auto outcome = factorise(m_weight_double, m_double);
    if (outcome == Factorisation::not_convergent) {
        if (factorise(m_weight, m_long) == Factorisation::not_convergent) return;
        std::call_once(m_long_once, [] {});  // made
        assign(m_double, m_long);
        auto in_range = [](const std::vector<double>& values) {
            return std::all_of(values.begin(), values.end(),
                               [](double y) { return std::abs(y) >= kFloor; });
        };
        outcome = in_range(m_double.l) && in_range(m_double.u) ? Factorisation::complete
                                                               : Factorisation::incomplete;
    }
    m_convergent = true;
    m_double_complete = weights_in_range && outcome == Factorisation::complete;
    u_by_rows();
}

const PathSums::Values<long double>& PathSums::long_values() const {
    std::call_once(m_long_once, [this] {
        // doubles found every pivot positive; long double, more exact, could only disagree at
        // the very edge of the convergent region, where the doubles are kept
        if (m_double_complete || factorise(m_weight, m_long) == Factorisation::not_convergent)
            assign(m_long, m_double);
    });
    return m_long;
}

void PathSums::u_by_rows() {
    const auto& entry = m_pattern->m_ur_entry;
    m_u_by_rows.resize(entry.size());
    for (std::size_t at = 0; at < entry.size(); ++at) m_u_by_rows[at] = m_double.u[entry[at]];
}

void FactorSeeds::add(const FactorSeeds& other) {
    auto sum = [](std::vector<double>& to, const std::vector<double>& from) {
        for (std::size_t i = 0; i < to.size(); ++i) to[i] += from[i];
    };
    sum(l, other.l), sum(u, other.u), sum(pivot, other.pivot);
}

FactorSeeds PathSums::zero_seeds() const {
    return {std::vector<double>(m_double.l.size(), 0.0),
            std::vector<double>(m_u_by_rows.size(), 0.0),
            std::vector<double>(m_double.pivot.size(), 0.0)};
}

namespace {

// Dense work vectors over the positions, zero outside what a solve touched (each solve clears
// what it wrote), and the positions one edge reaches, per thread.
struct ReachWork {
    std::vector<double> v, v_bar, g, w, h;
    std::vector<std::uint32_t> mark, stack, reach_l, reach_u;
    std::uint32_t stamp = 0;
    std::vector<std::uint32_t> origin_start;  // each origin's solve in reach_all / w_all
    std::vector<std::uint32_t> reach_all;
    std::vector<double> w_all;
    std::vector<double> a;  // shift G(o, d) per origin, and shift G(d, d) last
    void size_for(std::size_t n) {
        if (v.size() == n) return;
        for (auto* x : {&v, &v_bar, &g, &w, &h}) x->assign(n, 0.0);
        mark.assign(n, 0);
        stamp = 0;
    }
    // The positions reachable from `from` through the compressed lists (start, next), sorted:
    // the order in which a solve that starts from `from` may visit them.
    void reach(std::uint32_t from, const std::vector<std::uint32_t>& start,
               const std::vector<std::uint32_t>& next, std::vector<std::uint32_t>& out) {
        if (++stamp == 0) std::fill(mark.begin(), mark.end(), 0), stamp = 1;
        out.clear();
        stack.assign(1, from);
        mark[from] = stamp;
        while (!stack.empty()) {
            const auto i = stack.back();
            stack.pop_back();
            out.push_back(i);
            for (auto p = start[i]; p < start[i + 1]; ++p)
                if (const auto r = next[p]; mark[r] != stamp) mark[r] = stamp, stack.push_back(r);
        }
        std::sort(out.begin(), out.end());
    }
};

}  // namespace

// With P (I - M) P^T = L U, G(o, d) = e_o^T U^-1 L^-1 e_d = w . v for v = L^-1 e_d (nonzero
// only where d's position reaches through L's columns) and w = U^-T e_o (where o's reaches
// through U's rows). The derivatives come from the same solves backwards: for
// phi = sum of lambda_o log(w_o . v), with v_bar = sum lambda_o w_o / a_o and
// w_bar_o = lambda_o v / a_o,
//   d phi / d L(q, k) = -g_q v_k,        g = L^-T v_bar    (on d's reach only),
//   d phi / d U(j, i) = -w_j h_i,        h = U^-1 w_bar    (on o's reach only),
// and the same for U's pivots (i = j). Origins carry lambda = c_o, d itself -N_d.
std::optional<double> PathSums::add_log_partitions(
    graph::EdgeIndex d, std::span<const std::pair<std::uint32_t, double>> origins, double shift,
    double safe, FactorSeeds& seeds) const {
    const auto& p = *m_pattern;
    thread_local ReachWork work;
    auto& k = work;
    k.size_for(p.m_position.size());
    const auto& l = m_double.l;
    const auto& u = m_u_by_rows;
    const auto& inv = m_double.inverse_diag;
    const double half = std::sqrt(shift);

    // v = half L^-1 e_d, forward over d's reach
    const auto pd = p.m_position[d.value()];
    k.reach(pd, p.m_l_start, p.m_l_row, k.reach_l);
    k.v[pd] = half;
    for (const auto j : k.reach_l) {
        const double vj = k.v[j];
        if (vj == 0) continue;
        for (auto q = p.m_l_start[j]; q < p.m_l_start[j + 1]; ++q) k.v[p.m_l_row[q]] -= l[q] * vj;
    }

    // w = half U^-T e_o for every origin and for d, forward over its reach; a = w . v
    const std::size_t count = origins.size() + 1;
    k.origin_start.assign(1, 0);
    k.reach_all.clear(), k.w_all.clear();
    auto& a = k.a;
    a.resize(count);
    for (std::size_t i = 0; i < count; ++i) {
        const auto po = p.m_position[i < origins.size() ? origins[i].first : d.value()];
        k.reach(po, p.m_ur_start, p.m_ur_col, k.reach_u);
        k.w[po] = half;
        double dot = 0;
        for (const auto j : k.reach_u) {
            const double wj = k.w[j] * inv[j];
            k.w[j] = 0;
            k.reach_all.push_back(j);
            k.w_all.push_back(wj);
            dot += wj * k.v[j];
            if (wj == 0) continue;
            for (auto q = p.m_ur_start[j]; q < p.m_ur_start[j + 1]; ++q)
                k.w[p.m_ur_col[q]] -= u[q] * wj;
        }
        k.origin_start.push_back(static_cast<std::uint32_t>(k.reach_all.size()));
        a[i] = dot;
    }
    auto clear_v = [&] {
        for (const auto j : k.reach_l) k.v[j] = 0;
    };
    const double add = a.back();  // shift G(d, d), at least shift
    if (!(add >= shift) || !std::isfinite(add)) {
        clear_v();
        return std::nullopt;
    }
    double value = 0, trips = 0;
    for (std::size_t i = 0; i < origins.size(); ++i) {
        if (!(a[i] > safe) || !std::isfinite(a[i])) {
            clear_v();
            return std::nullopt;
        }
        // log Z from the ratio where it is a normal double: the two logs apart are each about
        // log(shift) = 552 and their difference would keep two digits fewer
        const double z = a[i] / add;
        value += origins[i].second * (z >= 1e-300 ? std::log(z) : std::log(a[i]) - std::log(add));
        trips += origins[i].second;
    }

    // Backwards: h = U^-1 w_bar over each origin's reach (its U seeds), v_bar summed
    for (std::size_t i = 0; i < count; ++i) {
        const double lambda = (i < origins.size() ? origins[i].second : -trips) / a[i];
        const auto first = k.origin_start[i], last = k.origin_start[i + 1];
        for (auto at = last; at-- > first;) {
            const auto j = k.reach_all[at];
            const double wj = k.w_all[at];
            double acc = lambda * k.v[j];
            for (auto q = p.m_ur_start[j]; q < p.m_ur_start[j + 1]; ++q) {
                const double hi = k.h[p.m_ur_col[q]];
                acc -= u[q] * hi;
                seeds.u[q] -= wj * hi;
            }
            const double hj = acc * inv[j];
            k.h[j] = hj;
            seeds.pivot[j] -= wj * hj;
            k.v_bar[j] += lambda * wj;
        }
        for (auto at = first; at < last; ++at) k.h[k.reach_all[at]] = 0;
    }
    // g = L^-T v_bar over d's reach (its L seeds)
    for (auto it = k.reach_l.rbegin(); it != k.reach_l.rend(); ++it) {
        const auto j = *it;
        const double vj = k.v[j];
        double acc = k.v_bar[j];
        for (auto q = p.m_l_start[j]; q < p.m_l_start[j + 1]; ++q) {
            const double gi = k.g[p.m_l_row[q]];
            acc -= l[q] * gi;
            seeds.l[q] -= gi * vj;
        }
        k.g[j] = acc;
    }
    for (const auto j : k.reach_l) k.g[j] = 0;
    for (const auto j : k.reach_all) k.v_bar[j] = 0;
    clear_v();
    return value;
}

// The numeric LU (factorise) run backwards, column by column from the last: every quantity of
// column j's forward pass is known from the factors (x's final rows are L(:, j) U(j, j), the
// rows read as U(:, j) are U's entries), so nothing of the forward pass is stored.
void PathSums::move_counts(const FactorSeeds& seeds, std::vector<double>& out) const {
    const auto& p = *m_pattern;
    const std::size_t n = p.m_position.size();
    const auto& l = m_double.l;
    const auto& u = m_double.u;
    std::vector<double> l_bar = seeds.l, u_bar(u.size()), x_bar(n, 0.0);
    for (std::size_t at = 0; at < p.m_ur_entry.size(); ++at) u_bar[p.m_ur_entry[at]] = seeds.u[at];
    out.assign(m_weight_double.size(), 0.0);
    for (std::size_t j = n; j-- > 0;) {
        const double inv = m_double.inverse_diag[j];
        // L(:, j) = x inv over the rows below j: x_r = L(r, j) pivot
        double pivot_bar = seeds.pivot[j], s = 0;
        for (auto q = p.m_l_start[j]; q < p.m_l_start[j + 1]; ++q) {
            x_bar[p.m_l_row[q]] += l_bar[q] * inv;
            s += l_bar[q] * l[q];
        }
        pivot_bar -= s * inv;
        x_bar[j] += pivot_bar;
        // each U(k, j) read from x, then k's column of L subtracted, in reverse
        for (auto e = p.m_u_start[j + 1]; e-- > p.m_u_start[j];) {
            const auto kk = p.m_u_row[e];
            const double ukj = u[e];
            double acc = u_bar[e];
            for (auto q = p.m_l_start[kk]; q < p.m_l_start[kk + 1]; ++q) {
                const double xr = x_bar[p.m_l_row[q]];
                acc -= xr * l[q];
                l_bar[q] -= xr * ukj;
            }
            x_bar[kk] += acc;
        }
        // x began as column j of P (I - M) P^T: -m(t) at each move's row
        for (auto e = p.m_a_start[j]; e < p.m_a_start[j + 1]; ++e) {
            const auto t = p.m_a_transition[e];
            out[t] = -m_weight_double[t] * x_bar[p.m_a_row[e]];
        }
        for (auto e = p.m_u_start[j]; e < p.m_u_start[j + 1]; ++e) x_bar[p.m_u_row[e]] = 0;
        for (auto q = p.m_l_start[j]; q < p.m_l_start[j + 1]; ++q) x_bar[p.m_l_row[q]] = 0;
        x_bar[j] = 0;
    }
}

template <typename S>
Factors<S> PathSums::factors() const {
    const auto& p = *m_pattern;
    const Values<S>* v = nullptr;
    if constexpr (std::is_same_v<S, double>)
        v = &m_double;
    else if constexpr (std::is_same_v<S, long double>)
        v = &long_values();
    else
        v = &extended().values;
    return {p.m_position, p.m_l_start, p.m_l_row, p.m_u_start,
            p.m_u_row,    v->l,        v->u,      v->inverse_diag};
}

// Made on first need, once, whichever thread asks first: most evaluations (short trips) never
// solve in Extended, and the copy is 16 bytes per factor entry.
const PathSums::ExtendedCopy& PathSums::extended() const {
    std::call_once(m_extended_once, [this] {
        assign(m_extended.values, long_values());
        m_extended.weights.assign(m_weight.begin(), m_weight.end());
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
