#pragma once
// The triangular solves with the LU factors of I - M (path_sums.hpp), on plain compressed
// columns, for blocks of double, long double and Extended values.
//
// Why compiled twice. The solves are nearly all of a gradient's time, and their inner loops run
// over a block's columns, which AVX2 does four at a time where the x86-64 baseline (SSE2) does
// two and has no 64-bit integer compare, which the Extended updates need. triangular_solves.cpp
// is built once for the baseline (namespace `baseline`) and once with -mavx2 (namespace `avx2`,
// without FMA: the same roundings in the same order, so both give the same bits), and PathSums
// takes the AVX2 build where the processor has it.
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "maxent/extended.hpp"

namespace routepref::maxent {

template <typename Scalar>
class BasicBlock;

// P (I - M) P^T = L U: L unit lower and U upper (diagonal apart, inverted), compressed
// columns in elimination positions, rows in increasing order.
template <typename S>
struct Factors {
    const std::vector<std::uint32_t>& position;  // elimination position of each edge
    const std::vector<std::uint32_t>&l_start, &l_row, &u_start, &u_row;
    const std::vector<S>&l, &u, &inverse_diag;
};

// The joint solves of PathSums::add_log_partitions: blocks of `width` columns (one of the two
// below) over the positions `rows` (increasing) that their first edges reach through one
// factor, row by row, `slot` giving each position's row in the block. L's columns (unit
// diagonal, inverse_diag null) or U's rows (U^T, its pivots inverted in inverse_diag). Wide
// blocks where positions near each other share most of their reach (nested dissection: the
// separators above them), so that one pass over a factor entry serves many right-hand sides;
// narrow ones where they do not (COLAMD), so that a block's union reach stays close to each
// column's own. Measured in docs/model.md.
inline constexpr std::size_t kNarrowJoint = 4, kWideJoint = 32;
// a wide sweep's last block where it has this many columns or fewer (PathSums::joint_lanes)
inline constexpr std::size_t kHalfWideJoint = kWideJoint / 2;
struct JointSweep {
    std::size_t width;
    const std::vector<std::uint32_t>& rows;
    const std::uint32_t* slot;
    const std::vector<std::uint32_t>&start, &index;
    const std::vector<double>& entries;
    const std::vector<double>* inverse_diag;
};

#define ROUTEPREF_TRIANGULAR_SOLVES(ns)                                                           \
    namespace ns {                                                                                \
    template <typename S>                                                                         \
    void solve(const Factors<S>& f, BasicBlock<S>& x);                                            \
    template <typename S>                                                                         \
    void solve_transposed(const Factors<S>& f, BasicBlock<S>& x);                                 \
    template <typename S>                                                                         \
    std::pair<S, S> from_and_to(const Factors<S>& f, std::uint32_t from, std::uint32_t to, S s);  \
    template <typename S>                                                                         \
    void move_flows(const BasicBlock<S>& y, const BasicBlock<S>& z, const std::uint32_t* sources, \
                    const std::uint32_t* targets, const std::vector<S>& weights, double* out);    \
    /* x <- T^-1 x for the sweep's factor T, in place; and back <- T^-T back, in place, each      \
       entry's seed less the sum over the columns of its backward x forward values */             \
    void joint_forward(const JointSweep& s, double* x);                                           \
    void joint_backward(const JointSweep& s, const double* forward, double* back, double* seeds,  \
                        double* pivot_seeds);                                                     \
    }
ROUTEPREF_TRIANGULAR_SOLVES(baseline)
ROUTEPREF_TRIANGULAR_SOLVES(avx2)
#undef ROUTEPREF_TRIANGULAR_SOLVES

// Whether this processor runs the avx2 build.
bool has_avx2();

}  // namespace routepref::maxent
