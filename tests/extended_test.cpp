// Extended numbers (m * 2^e) against long double, whose 15-bit exponent holds every value
// drawn here exactly enough to serve as the oracle; and the two builds of the triangular solves
// (baseline and AVX2) against each other, bit for bit.
#include "maxent/extended.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <memory>
#include <random>

#include "graph/features.hpp"
#include "maxent/path_sums.hpp"
#include "maxent/triangular_solves.hpp"
#include "tests/test_graphs.hpp"

namespace routepref::maxent {
namespace {

// An Extended value as a long double (the tests keep exponents within its range).
long double as_long_double(Extended x) {
    return x.m == 0 ? 0.0L : std::ldexp(static_cast<long double>(x.m), static_cast<int>(x.e));
}

TEST(Extended, ArithmeticEqualsLongDoubleFarBeyondADoublesRange) {
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> mant(-1, 1);
    std::uniform_int_distribution<int> expo(-15000, 15000);
    for (int i = 0; i < 20000; ++i) {
        const long double a = std::ldexp(static_cast<long double>(mant(rng)), expo(rng) / 2);
        const long double b = std::ldexp(static_cast<long double>(mant(rng)), expo(rng) / 2);
        const Extended x(a), y(b);
        ASSERT_GE(std::abs(x.m), 0.5);
        ASSERT_LT(std::abs(x.m), 1.0);
        auto near = [](long double got, long double want) {
            return std::abs(got - want) <= 4e-16L * std::abs(want);
        };
        EXPECT_TRUE(near(as_long_double(x * y), a * b)) << i;
        EXPECT_TRUE(near(as_long_double(x / y), a / b)) << i;
        // a sum is as good as a double's: relative to the larger term
        const long double big = std::max(std::abs(a), std::abs(b));
        EXPECT_LE(std::abs(as_long_double(x + y) - (a + b)), 4e-16L * big) << i;
        EXPECT_LE(std::abs(as_long_double(x - y) - (a - b)), 4e-16L * big) << i;
        EXPECT_EQ(x < y, a < b) << i;
        EXPECT_EQ(x == y, a == b) << i;
        if (a > 0) {
            const double want = static_cast<double>(std::log(a));
            EXPECT_NEAR(log(x), want, 1e-12 * std::abs(want) + 1e-15) << i;
        }
    }
}

TEST(Extended, ZeroPowersOfTwoAndNormalisation) {
    EXPECT_EQ(Extended(0.0).m, 0.0);
    EXPECT_EQ(Extended(0.0).e, Extended::kZeroExponent);
    EXPECT_EQ(pow2(0), 1.0);
    EXPECT_EQ(pow2(-1022), std::ldexp(1.0, -1022));
    EXPECT_EQ(pow2(-1023), 0.0);  // below the normal range: 0, never a subnormal
    EXPECT_EQ(pow2(Extended::kZeroExponent), 0.0);
    EXPECT_EQ(pow2(1023), std::ldexp(1.0, 1023));
    EXPECT_TRUE(std::isinf(pow2(1024)));
    const Extended x = normalised(12.0, 3);  // 12 * 8 = 0.75 * 2^7
    EXPECT_EQ(x.m, 0.75);
    EXPECT_EQ(x.e, 7);
    EXPECT_EQ(normalised(std::numeric_limits<double>::denorm_min(), 5).m, 0.0);
    EXPECT_EQ(to_double(Extended(1e-300) * Extended(1e-300) / Extended(1e-300)), 1e-300);
    EXPECT_FALSE(isfinite(Extended(std::numeric_limits<double>::infinity())));
}

// The AVX2 build must give the baseline's bits: the same operations in the same order.
template <typename S>
void expect_builds_agree(const PathSums& sums, std::size_t n, std::size_t width) {
    std::mt19937_64 rng(width);
    std::uniform_real_distribution<double> u(0, 1);
    BasicBlock<S> a(n, width);
    for (std::size_t r = 0; r < n; ++r)
        for (std::size_t c = 0; c < width; ++c)
            if (u(rng) < 0.2) a(r, c) = S(u(rng));
    for (bool transposed : {false, true}) {
        BasicBlock<S> x = a, y = a;
        if (transposed) {
            baseline::solve_transposed(sums.factors<S>(), x);
            avx2::solve_transposed(sums.factors<S>(), y);
        } else {
            baseline::solve(sums.factors<S>(), x);
            avx2::solve(sums.factors<S>(), y);
        }
        for (std::size_t r = 0; r < n; ++r)
            for (std::size_t c = 0; c < width; ++c) {
                const double xv = static_cast<double>(x(r, c)), yv = static_cast<double>(y(r, c));
                ASSERT_EQ(std::bit_cast<std::uint64_t>(xv), std::bit_cast<std::uint64_t>(yv))
                    << "row " << r << " column " << c << (transposed ? " (transposed)" : "");
                ASSERT_GT(std::abs(xv) + (a(r, c) == S(0)), 0.0);
            }
    }
}

// A 12 x 12 grid under turn costs, factorised.
struct TurnGrid {
    graph::RoadGraph g = testing::grid_graph(12, 12, 3);
    std::unique_ptr<const PathSums> sums;
    TurnGrid() {
        const auto f = graph::compute_features(g, {"travel_time", "turn_left", "turn_uturn"});
        Eigen::VectorXd ec, tc;
        graph::costs(f, (Eigen::VectorXd(3) << 0.3, 1.0, 2.0).finished(), ec, tc);
        sums = std::make_unique<const PathSums>(g, ec, tc);
    }
};

TEST(TriangularSolves, TheAvx2BuildGivesTheBaselinesBits) {
    if (!has_avx2()) GTEST_SKIP() << "this processor has no AVX2";
    const TurnGrid grid;
    const auto& [g, sums_ptr] = grid;
    const PathSums& sums = *sums_ptr;
    ASSERT_TRUE(sums.convergent());
    for (std::size_t width : {1u, 2u, 3u, 8u}) {
        expect_builds_agree<double>(sums, g.num_edges(), width);
        expect_builds_agree<Extended>(sums, g.num_edges(), width);
    }
}

// The joint solves' sweeps too, at both widths, scaled (U's way) and not (L's), forward and
// backward, seeds included: over every position of L's columns, so that every entry counts.
TEST(TriangularSolves, TheAvx2BuildOfTheJointSweepsGivesTheBaselinesBits) {
    if (!has_avx2()) GTEST_SKIP() << "this processor has no AVX2";
    const TurnGrid grid;
    const auto& [g, sums_ptr] = grid;
    const PathSums& sums = *sums_ptr;
    ASSERT_TRUE(sums.convergent());
    const auto factors = sums.factors<double>();
    const std::size_t n = g.num_edges();
    std::vector<std::uint32_t> rows(n), slot(n);
    for (std::uint32_t i = 0; i < n; ++i) rows[i] = slot[i] = i;
    auto same_bits = [](const std::vector<double>& a, const std::vector<double>& b) {
        ASSERT_EQ(a.size(), b.size());
        for (std::size_t i = 0; i < a.size(); ++i)
            ASSERT_EQ(std::bit_cast<std::uint64_t>(a[i]), std::bit_cast<std::uint64_t>(b[i]))
                << "entry " << i;
    };
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(0, 1);
    for (const std::size_t width : {kNarrowJoint, kHalfWideJoint, kWideJoint})
        for (const bool scaled : {false, true}) {
            const JointSweep s{width,
                               rows,
                               slot.data(),
                               factors.l_start,
                               factors.l_row,
                               factors.l,
                               scaled ? &factors.inverse_diag : nullptr};
            std::vector<double> x(n * width), back(n * width);
            for (std::size_t i = 0; i < x.size(); ++i) {
                x[i] = u(rng) < 0.1 ? u(rng) : 0.0;
                back[i] = u(rng) < 0.1 ? u(rng) : 0.0;
            }
            auto x1 = x, x2 = x, back1 = back, back2 = back;
            baseline::joint_forward(s, x1.data());
            avx2::joint_forward(s, x2.data());
            same_bits(x1, x2);
            std::vector<double> seeds1(factors.l.size(), 0.0), seeds2 = seeds1, pivots1(n, 0.0),
                                                               pivots2 = pivots1;
            baseline::joint_backward(s, x1.data(), back1.data(), seeds1.data(), pivots1.data());
            avx2::joint_backward(s, x2.data(), back2.data(), seeds2.data(), pivots2.data());
            same_bits(back1, back2);
            same_bits(seeds1, seeds2);
            same_bits(pivots1, pivots2);
            EXPECT_NE(x1, x);  // the sweeps did something
            EXPECT_NE(seeds1, std::vector<double>(factors.l.size(), 0.0));
        }
}

}  // namespace
}  // namespace routepref::maxent
