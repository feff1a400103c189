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
    }
ROUTEPREF_TRIANGULAR_SOLVES(baseline)
ROUTEPREF_TRIANGULAR_SOLVES(avx2)
#undef ROUTEPREF_TRIANGULAR_SOLVES

// Whether this processor runs the avx2 build.
bool has_avx2();

}  // namespace routepref::maxent
