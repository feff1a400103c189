// Built twice, see triangular_solves.hpp: ROUTEPREF_KERNELS names the namespace.
#include "maxent/triangular_solves.hpp"

#include <algorithm>
#include <bit>
#include <stdexcept>
#include <type_traits>

#include "maxent/path_sums.hpp"

#ifndef ROUTEPREF_KERNELS
#error "define ROUTEPREF_KERNELS (baseline or avx2)"
#endif

namespace routepref::maxent::ROUTEPREF_KERNELS {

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

// Blocks are solved W columns at a time, W fixed at compile time (1, 2, 4 or 8): `run` gets
// the W for `width` columns.
template <typename Run>
void for_width(std::size_t width, Run&& run) {
    if (width == 1)
        run(std::integral_constant<std::size_t, 1>{});
    else if (width == 2)
        run(std::integral_constant<std::size_t, 2>{});
    else if (width <= 4)
        run(std::integral_constant<std::size_t, 4>{});
    else if (width <= 8)
        run(std::integral_constant<std::size_t, 8>{});
    else
        throw std::invalid_argument("PathSums: blocks of at most 8 columns");
}

// Rows of `x` in elimination order, padded to W columns, solved, and put back.
template <typename S, typename Solve>
void by_width(BasicBlock<S>& x, const Index& position, Solve&& solve) {
    const std::size_t n = x.rows();
    auto run = [&]<std::size_t W>(std::integral_constant<std::size_t, W>) {
        auto& work = gather<W>(position, x);
        solve(std::integral_constant<std::size_t, W>{}, work.data(), n);
        scatter<W>(position, work, x);
    };
    for_width(x.width(), run);
}

// The same two substitutions on Extended values (extended.hpp), kept as a block of mantissas
// m and one of exponents e (W of each per row): every update aligns the two exponents, so the
// loops over the W columns carry no branch. A row is normalised when it is final; until then
// its mantissa is a sum of terms of at most 1 relative to its exponent, which stays far from
// overflow.
template <std::size_t W>
inline void normalise_row(double* m, std::int64_t* e) {
    for (std::size_t c = 0; c < W; ++c) {
        const auto bits = std::bit_cast<std::uint64_t>(m[c]);
        const auto biased = static_cast<std::int64_t>((bits >> 52) & 0x7ff);
        const double mant = std::bit_cast<double>((bits & ~(std::uint64_t{0x7ff} << 52)) |
                                                  (std::uint64_t{1022} << 52));
        // subnormal or zero: 0; inf or NaN: kept in m (the likelihood checks it)
        m[c] = biased == 0 ? 0.0 : biased == 0x7ff ? m[c] : mant;
        e[c] = biased == 0 ? Extended::kZeroExponent : biased == 0x7ff ? 0 : e[c] + biased - 1022;
    }
}

// x_i <- x_i - v x_j for W columns, in Extended: both terms scaled to the larger exponent.
template <std::size_t W>
inline void subtract_scaled(double* mi, std::int64_t* ei, Extended v, const double* mj,
                            const std::int64_t* ej) {
    for (std::size_t c = 0; c < W; ++c) {
        const std::int64_t t = ej[c] + v.e, a = ei[c], top = std::max(a, t);
        mi[c] = mi[c] * pow2_at_most_1(a - top) - v.m * mj[c] * pow2_at_most_1(t - top);
        ei[c] = top;
    }
}

template <std::size_t W, bool Forward, bool Scaled>
void substitute_columns_extended(const Index& start, const Index& row,
                                 const std::vector<Extended>& value,
                                 const std::vector<Extended>& inverse_diag, double* m,
                                 std::int64_t* e, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) {
        const std::size_t j = Forward ? i : n - 1 - i;
        double* mj = m + j * W;
        std::int64_t* ej = e + j * W;
        if constexpr (Scaled)
            for (std::size_t c = 0; c < W; ++c)
                mj[c] *= inverse_diag[j].m, ej[c] += inverse_diag[j].e;
        normalise_row<W>(mj, ej);
        double xm[W];
        std::int64_t xe[W];
        bool zero = true;
        for (std::size_t c = 0; c < W; ++c) xm[c] = mj[c], xe[c] = ej[c], zero = zero && xm[c] == 0;
        if (zero) continue;
        for (auto p = start[j]; p < start[j + 1]; ++p) {
            const std::size_t r = std::size_t{row[p]} * W;
            subtract_scaled<W>(m + r, e + r, value[p], xm, xe);
        }
    }
}

template <std::size_t W, bool Forward, bool Scaled>
void substitute_rows_extended(const Index& start, const Index& row,
                              const std::vector<Extended>& value,
                              const std::vector<Extended>& inverse_diag, double* m, std::int64_t* e,
                              std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) {
        const std::size_t j = Forward ? i : n - 1 - i;
        double am[W];
        std::int64_t ae[W];
        for (std::size_t c = 0; c < W; ++c) am[c] = m[j * W + c], ae[c] = e[j * W + c];
        for (auto p = start[j]; p < start[j + 1]; ++p) {
            const std::size_t r = std::size_t{row[p]} * W;
            subtract_scaled<W>(am, ae, value[p], m + r, e + r);
        }
        if constexpr (Scaled)
            for (std::size_t c = 0; c < W; ++c)
                am[c] *= inverse_diag[j].m, ae[c] += inverse_diag[j].e;
        normalise_row<W>(am, ae);
        for (std::size_t c = 0; c < W; ++c) m[j * W + c] = am[c], e[j * W + c] = ae[c];
    }
}

// by_width for Extended blocks: rows in elimination order, split into mantissas and exponents.
template <typename Solve>
void by_width_extended(BasicBlock<Extended>& x, const Index& position, Solve&& solve) {
    const std::size_t n = x.rows(), w = x.width();
    auto run = [&]<std::size_t W>(std::integral_constant<std::size_t, W>) {
        thread_local std::vector<double> m;
        thread_local std::vector<std::int64_t> e;
        m.assign(n * W, 0.0);
        e.assign(n * W, Extended::kZeroExponent);
        for (std::size_t i = 0; i < n; ++i) {
            const std::size_t r = std::size_t{position[i]} * W;
            for (std::size_t c = 0; c < w; ++c) m[r + c] = x(i, c).m, e[r + c] = x(i, c).e;
        }
        solve(std::integral_constant<std::size_t, W>{}, m.data(), e.data(), n);
        for (std::size_t i = 0; i < n; ++i) {
            const std::size_t r = std::size_t{position[i]} * W;
            for (std::size_t c = 0; c < w; ++c) x(i, c) = Extended::raw(m[r + c], e[r + c]);
        }
    };
    for_width(w, run);
}

}  // namespace

// P A P^T = L U, so A^-1 = P^T U^-1 L^-1 P and A^-T = P^T L^-T U^-T P.
template <typename S>
void solve(const Factors<S>& f, BasicBlock<S>& x) {
    if constexpr (std::is_same_v<S, Extended>) {
        by_width_extended(x, f.position,
                          [&]<std::size_t W>(std::integral_constant<std::size_t, W>, double* m,
                                             std::int64_t* e, std::size_t n) {
                              substitute_columns_extended<W, true, false>(f.l_start, f.l_row, f.l,
                                                                          f.inverse_diag, m, e, n);
                              substitute_columns_extended<W, false, true>(f.u_start, f.u_row, f.u,
                                                                          f.inverse_diag, m, e, n);
                          });
    } else {
        by_width(
            x, f.position,
            [&]<std::size_t W>(std::integral_constant<std::size_t, W>, S* work, std::size_t n) {
                substitute_columns<W, true, false>(f.l_start, f.l_row, f.l, f.inverse_diag, work,
                                                   n);
                substitute_columns<W, false, true>(f.u_start, f.u_row, f.u, f.inverse_diag, work,
                                                   n);
            });
    }
}

template <typename S>
void solve_transposed(const Factors<S>& f, BasicBlock<S>& x) {
    if constexpr (std::is_same_v<S, Extended>) {
        by_width_extended(x, f.position,
                          [&]<std::size_t W>(std::integral_constant<std::size_t, W>, double* m,
                                             std::int64_t* e, std::size_t n) {
                              substitute_rows_extended<W, true, true>(f.u_start, f.u_row, f.u,
                                                                      f.inverse_diag, m, e, n);
                              substitute_rows_extended<W, false, false>(f.l_start, f.l_row, f.l,
                                                                        f.inverse_diag, m, e, n);
                          });
    } else {
        by_width(
            x, f.position,
            [&]<std::size_t W>(std::integral_constant<std::size_t, W>, S* work, std::size_t n) {
                substitute_rows<W, true, true>(f.u_start, f.u_row, f.u, f.inverse_diag, work, n);
                substitute_rows<W, false, false>(f.l_start, f.l_row, f.l, f.inverse_diag, work, n);
            });
    }
}

template <typename S>
std::pair<S, S> from_and_to(const Factors<S>& f, std::uint32_t from, std::uint32_t to, S s) {
    // L z = s e_to is zero above to's position; U x = z is needed only down to the lower of
    // the two positions. Values are those of solve(), to the bit: the same updates in the
    // same order, minus the ones that only touch zeros or unwanted rows.
    const std::size_t n = f.position.size(), fp = f.position[from], tp = f.position[to];
    thread_local std::vector<S> work;
    work.assign(n, S(0));
    work[tp] = s;
    substitute_columns<1, true, false>(f.l_start, f.l_row, f.l, f.inverse_diag, work.data(), n, tp);
    substitute_columns<1, false, true>(f.u_start, f.u_row, f.u, f.inverse_diag, work.data(), n,
                                       std::min(fp, tp));
    return {work[fp], work[tp]};
}

// out[t] = weight[t] * sum over columns of y(source t, c) z(target t, c).
template <typename S>
void move_flows(const BasicBlock<S>& y, const BasicBlock<S>& z, const std::uint32_t* sources,
                const std::uint32_t* targets, const std::vector<S>& weights, double* out) {
    const std::size_t cols = y.width();
    for (std::size_t t = 0; t < weights.size(); ++t) {
        const S* ys = y.row(sources[t]);
        const S* za = z.row(targets[t]);
        double sum = 0;
        if constexpr (std::is_same_v<S, Extended>) {
            const Extended w = weights[t];
            for (std::size_t c = 0; c < cols; ++c)
                sum += ys[c].m * za[c].m * w.m * pow2(ys[c].e + za[c].e + w.e);
        } else {
            for (std::size_t c = 0; c < cols; ++c) sum += ys[c] * za[c];
            sum *= weights[t];
        }
        out[t] = sum;
    }
}

namespace {
// the sum over the columns of x y in a fixed order (four partial sums, then pairwise): no
// chain of dependent additions, and the same bits in either build
template <std::size_t JW>
inline double joint_dot(const double* x, const double* y) {
    static_assert(JW % 4 == 0);
    double s[4] = {0, 0, 0, 0};
    for (std::size_t c = 0; c < JW; c += 4)
        for (std::size_t m = 0; m < 4; ++m) s[m] += x[c + m] * y[c + m];
    return (s[0] + s[1]) + (s[2] + s[3]);
}

template <std::size_t JW, bool Scaled>
void joint_forward_impl(const JointSweep& s, double* x) {
    for (std::size_t i = 0; i < s.rows.size(); ++i) {
        const auto j = s.rows[i];
        double* xi = x + i * JW;
        double xj[JW];
        bool zero = true;
        for (std::size_t c = 0; c < JW; ++c) {
            if constexpr (Scaled) xi[c] *= (*s.inverse_diag)[j];
            xj[c] = xi[c];
            zero &= xj[c] == 0;
        }
        if (zero) continue;
        for (auto q = s.start[j]; q < s.start[j + 1]; ++q) {
            double* y = x + std::size_t{s.slot[s.index[q]]} * JW;
            const double e = s.entries[q];
            for (std::size_t c = 0; c < JW; ++c) y[c] -= e * xj[c];
        }
    }
}

template <std::size_t JW, bool Scaled>
void joint_backward_impl(const JointSweep& s, const double* forward, double* back, double* seeds,
                         double* pivot_seeds) {
    for (std::size_t i = s.rows.size(); i-- > 0;) {
        const auto j = s.rows[i];
        const double* x = forward + i * JW;
        double* bi = back + i * JW;
        double acc[JW];
        std::copy(bi, bi + JW, acc);
        for (auto q = s.start[j]; q < s.start[j + 1]; ++q) {
            const double* b = back + std::size_t{s.slot[s.index[q]]} * JW;
            const double e = s.entries[q];
            for (std::size_t c = 0; c < JW; ++c) acc[c] -= e * b[c];
            seeds[q] -= joint_dot<JW>(b, x);
        }
        if constexpr (Scaled)
            for (std::size_t c = 0; c < JW; ++c) acc[c] *= (*s.inverse_diag)[j];
        std::copy(acc, acc + JW, bi);
        if constexpr (Scaled) pivot_seeds[j] -= joint_dot<JW>(x, acc);
    }
}

// f(width) with the width a compile-time constant: the sweeps' three widths.
template <typename F>
void at_width(std::size_t width, F f) {
    if (width == kWideJoint)
        f(std::integral_constant<std::size_t, kWideJoint>{});
    else if (width == kHalfWideJoint)
        f(std::integral_constant<std::size_t, kHalfWideJoint>{});
    else if (width == kNarrowJoint)
        f(std::integral_constant<std::size_t, kNarrowJoint>{});
    else
        throw std::invalid_argument("joint sweeps: no such width");
}
}  // namespace

void joint_forward(const JointSweep& s, double* x) {
    at_width(s.width, [&](auto jw) {
        s.inverse_diag ? joint_forward_impl<jw, true>(s, x) : joint_forward_impl<jw, false>(s, x);
    });
}

void joint_backward(const JointSweep& s, const double* forward, double* back, double* seeds,
                    double* pivot_seeds) {
    at_width(s.width, [&](auto jw) {
        s.inverse_diag ? joint_backward_impl<jw, true>(s, forward, back, seeds, pivot_seeds)
                       : joint_backward_impl<jw, false>(s, forward, back, seeds, pivot_seeds);
    });
}

template void move_flows(const BasicBlock<double>&, const BasicBlock<double>&, const std::uint32_t*,
                         const std::uint32_t*, const std::vector<double>&, double*);
template void move_flows(const BasicBlock<Extended>&, const BasicBlock<Extended>&,
                         const std::uint32_t*, const std::uint32_t*, const std::vector<Extended>&,
                         double*);
template void solve(const Factors<double>&, BasicBlock<double>&);
template void solve(const Factors<long double>&, BasicBlock<long double>&);
template void solve(const Factors<Extended>&, BasicBlock<Extended>&);
template void solve_transposed(const Factors<double>&, BasicBlock<double>&);
template void solve_transposed(const Factors<long double>&, BasicBlock<long double>&);
template void solve_transposed(const Factors<Extended>&, BasicBlock<Extended>&);
template std::pair<double, double> from_and_to(const Factors<double>&, std::uint32_t, std::uint32_t,
                                               double);
template std::pair<long double, long double> from_and_to(const Factors<long double>&, std::uint32_t,
                                                         std::uint32_t, long double);

}  // namespace routepref::maxent::ROUTEPREF_KERNELS
