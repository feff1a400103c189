// PathSums against dense linear algebra: G = (I - M)^-1 from Eigen's dense LU, and the
// convergence test (every pivot positive) against the spectral radius from Eigen's
// eigenvalue solver; the move cost against the spectral radius of the transition matrix.
#include "maxent/path_sums.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <map>
#include <numeric>
#include <random>
#include <thread>

#include "maxent/move_cost.hpp"
#include "tests/test_graphs.hpp"
#include "tests/thread_team.hpp"

namespace routepref::maxent {
namespace {

const std::vector<std::string> kFeatures = {"travel_time", "length", "turn_left", "turn_right",
                                            "turn_uturn"};

Eigen::MatrixXd dense_m(const graph::RoadGraph& g, const Eigen::VectorXd& ec,
                        const Eigen::VectorXd& tc) {
    const auto n = static_cast<Eigen::Index>(g.num_edges());
    Eigen::MatrixXd m = Eigen::MatrixXd::Zero(n, n);
    for (std::uint32_t k = 0; k < g.num_edges(); ++k)
        for (auto t = g.first_out()[k]; t < g.first_out()[k + 1]; ++t) {
            const auto a = g.transition_targets()[t];
            m(k, a) += std::exp(-(tc[t] + ec[a]));
        }
    return m;
}

double spectral_radius(const Eigen::MatrixXd& m) {
    return Eigen::EigenSolver<Eigen::MatrixXd>(m, false).eigenvalues().cwiseAbs().maxCoeff();
}

// The edge and move costs of `g` under learned-looking weights.
void learned_costs(const graph::RoadGraph& g, Eigen::VectorXd& ec, Eigen::VectorXd& tc) {
    graph::costs(graph::compute_features(g, kFeatures),
                 (Eigen::VectorXd(5) << 0.2, 0.003, 0.8, 0.4, 1.5).finished(), ec, tc);
}

// A 3 x 4 grid under learned-looking weights, and G = (I - M)^-1 by Eigen's dense LU.
struct Grid {
    graph::RoadGraph g = testing::grid_graph(3, 4, 11);
    Eigen::VectorXd ec, tc;
    Eigen::MatrixXd inverse;
    Grid() {
        learned_costs(g, ec, tc);
        const auto n = static_cast<Eigen::Index>(g.num_edges());
        inverse = (Eigen::MatrixXd::Identity(n, n) - dense_m(g, ec, tc)).partialPivLu().inverse();
    }
};

template <typename Scalar>
void expect_equals_dense_inverse(std::size_t width, FactorPattern::Ordering ordering) {
    const Grid grid;
    const auto& [g, ec, tc, inverse] = grid;
    const PathSums sums(std::make_shared<const FactorPattern>(g, nullptr, ordering), ec, tc);
    ASSERT_TRUE(sums.convergent());
    const auto n = static_cast<Eigen::Index>(g.num_edges());
    BasicBlock<Scalar> col(g.num_edges(), width), row(g.num_edges(), width);
    const std::size_t nn = g.num_edges();
    auto col_of = [&](std::size_t c) { return (3 * c + 1) % nn; };
    auto row_of = [&](std::size_t c) { return (5 * c + 2) % nn; };
    for (std::size_t c = 0; c < width; ++c) {
        col(col_of(c), c) = 1;
        row(row_of(c), c) = 1;
    }
    sums.solve(col);
    sums.solve_transposed(row);
    for (std::size_t c = 0; c < width; ++c)
        for (Eigen::Index k = 0; k < n; ++k) {
            const double g_col = inverse(k, static_cast<Eigen::Index>(col_of(c)));
            const double g_row = inverse(static_cast<Eigen::Index>(row_of(c)), k);
            // relative, but doubles may lose what is below the smallest normal double
            EXPECT_NEAR(static_cast<double>(col(k, c)), g_col, 1e-12 * std::abs(g_col) + 1e-300);
            EXPECT_NEAR(static_cast<double>(row(k, c)), g_row, 1e-12 * std::abs(g_row) + 1e-300);
        }
}

TEST(PathSums, SolvesEqualTheDenseInverseForEveryBlockWidthAndOrdering) {
    using O = FactorPattern::Ordering;
    for (const auto ordering : {O::fewest_entries, O::colamd, O::nested_dissection})
        for (std::size_t width : {1u, 2u, 3u, 8u}) {
            expect_equals_dense_inverse<double>(width, ordering);
            expect_equals_dense_inverse<long double>(width, ordering);
            expect_equals_dense_inverse<Extended>(width, ordering);
        }
}

TEST(FactorPattern, KeepsTheOrderingWithFewerFactorEntries) {
    using O = FactorPattern::Ordering;
    // nested dissection has fewer on the first two, COLAMD on the third
    std::vector<O> kept;
    for (const auto& g : {testing::grid_graph(3, 4, 11), testing::grid_graph(12, 12, 3),
                          testing::grid_graph(7, 7, 13)}) {
        const FactorPattern best(g), colamd(g, nullptr, O::colamd),
            nested(g, nullptr, O::nested_dissection);
        EXPECT_EQ(best.factor_entries(),
                  std::min(colamd.factor_entries(), nested.factor_entries()));
        EXPECT_EQ(best.ordering(), nested.factor_entries() < colamd.factor_entries()
                                       ? O::nested_dissection
                                       : O::colamd);
        kept.push_back(best.ordering());
        // every pattern holds at least the matrix: the diagonal and each move
        EXPECT_GE(colamd.factor_entries(), g.num_edges() + g.num_transitions());
    }
    EXPECT_EQ(kept, (std::vector{O::nested_dissection, O::nested_dissection, O::colamd}));
}

// The factors' patterns against elimination on a dense matrix of flags: eliminating column k
// of P (I - M) P^T puts an entry at (i, j) for every i, j > k with entries at (i, k) and
// (k, j). Both orderings, on grids where the searches' pruning leaves out most of L.
TEST(FactorPattern, EqualsTheDenseSymbolicElimination) {
    using O = FactorPattern::Ordering;
    for (const auto& g : {testing::grid_graph(3, 4, 11), testing::grid_graph(7, 7, 13)})
        for (const auto ordering : {O::colamd, O::nested_dissection}) {
            const auto pattern = std::make_shared<const FactorPattern>(g, nullptr, ordering);
            const Eigen::VectorXd ec =
                Eigen::VectorXd::Constant(static_cast<Eigen::Index>(g.num_edges()), 1.0);
            const Eigen::VectorXd tc =
                Eigen::VectorXd::Zero(static_cast<Eigen::Index>(g.num_transitions()));
            const PathSums sums(pattern, ec, tc);
            const auto f = sums.factors<double>();
            const std::size_t n = g.num_edges();
            std::vector<std::vector<char>> entry(n, std::vector<char>(n, 0));
            for (std::size_t e = 0; e < n; ++e) entry[f.position[e]][f.position[e]] = 1;
            for (std::uint32_t k = 0; k < n; ++k)
                for (auto t = g.first_out()[k]; t < g.first_out()[k + 1]; ++t)
                    entry[f.position[k]][f.position[g.transition_targets()[t]]] = 1;
            for (std::size_t k = 0; k < n; ++k)
                for (std::size_t i = k + 1; i < n; ++i)
                    if (entry[i][k])
                        for (std::size_t j = k + 1; j < n; ++j)
                            if (entry[k][j]) entry[i][j] = 1;
            std::size_t entries = 0;
            for (std::size_t j = 0; j < n; ++j) {
                std::vector<std::uint32_t> u, l;
                for (std::uint32_t i = 0; i < n; ++i)
                    if (entry[i][j] && i != j) (i < j ? u : l).push_back(i);
                entries += u.size() + l.size() + 1;
                ASSERT_EQ(std::vector<std::uint32_t>(f.u_row.begin() + f.u_start[j],
                                                     f.u_row.begin() + f.u_start[j + 1]),
                          u)
                    << "U column " << j;
                ASSERT_EQ(std::vector<std::uint32_t>(f.l_row.begin() + f.l_start[j],
                                                     f.l_row.begin() + f.l_start[j + 1]),
                          l)
                    << "L column " << j;
            }
            EXPECT_EQ(pattern->factor_entries(), entries);
        }
}

// Every column once, in a group or the top; a group's columns read (the rows of U) and write
// (the rows of L) only its own columns and the top's: the elimination tree's promise, checked
// on the factors' patterns themselves.
TEST(FactorPattern, SplitsIntoGroupsThatNeedOnlyTheirOwnColumns) {
    using O = FactorPattern::Ordering;
    const auto g = testing::grid_graph(14, 14, 5);
    Eigen::VectorXd ec = Eigen::VectorXd::Constant(static_cast<Eigen::Index>(g.num_edges()), 1.0);
    Eigen::VectorXd tc = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(g.num_transitions()));
    for (const auto ordering : {O::colamd, O::nested_dissection}) {
        const auto pattern = std::make_shared<const FactorPattern>(g, nullptr, ordering);
        const PathSums sums(pattern, ec, tc);
        const auto f = sums.factors<double>();
        const std::size_t n = g.num_edges();
        for (std::size_t groups : {2u, 3u, 4u}) {
            const auto& split = pattern->split(groups);
            ASSERT_EQ(split.groups.size(), groups);
            constexpr std::size_t kTop = SIZE_MAX;
            std::vector<std::size_t> owner(n, SIZE_MAX - 1);
            for (std::size_t gr = 0; gr < groups; ++gr) {
                EXPECT_TRUE(std::is_sorted(split.groups[gr].begin(), split.groups[gr].end()));
                for (const auto j : split.groups[gr]) {
                    ASSERT_EQ(owner[j], SIZE_MAX - 1) << "column " << j << " twice";
                    owner[j] = gr;
                }
                // every group has work, and no group more than twice its share of it
                const double below =
                    std::accumulate(split.group_work.begin(), split.group_work.end(), 0.0);
                EXPECT_GT(split.groups[gr].size(), 0u);
                EXPECT_LE(split.group_work[gr], 2 * below / static_cast<double>(groups));
            }
            EXPECT_TRUE(std::is_sorted(split.top.begin(), split.top.end()));
            for (const auto j : split.top) {
                ASSERT_EQ(owner[j], SIZE_MAX - 1) << "column " << j << " twice";
                owner[j] = kTop;
            }
            // the top columns' entries in each group's rows of U and A, in column order
            std::vector<std::vector<std::uint32_t>> top_u(groups);
            for (const auto j : split.top)
                for (auto p = f.u_start[j]; p < f.u_start[j + 1]; ++p)
                    if (owner[f.u_row[p]] != kTop) top_u[owner[f.u_row[p]]].push_back(p);
            EXPECT_EQ(split.top_u, top_u);
            ASSERT_EQ(split.top_a.size(), groups);
            std::size_t top_a = 0;
            for (const auto& entries : split.top_a) top_a += entries.size();
            EXPECT_GT(top_a, 0u);
            // each top column's lead: the group of the first rows of its U column, as long as
            // they are that group's (none where a top row is first), and its places
            ASSERT_EQ(split.lead.size(), split.top.size());
            ASSERT_EQ(split.lead_end.size(), split.top.size());
            std::vector<std::vector<std::uint32_t>> lead_u(groups), lead_l(groups),
                lead_pivot(groups);
            std::size_t led = 0;
            for (std::size_t i = 0; i < split.top.size(); ++i) {
                const auto j = split.top[i];
                const auto first = f.u_start[j], last = f.u_start[j + 1], end = split.lead_end[i];
                const auto by = first < last ? owner[f.u_row[first]] : kTop;
                if (by == kTop) {
                    EXPECT_EQ(split.lead[i], groups);
                    EXPECT_EQ(end, first);
                    continue;
                }
                ++led;
                EXPECT_EQ(split.lead[i], by);
                ASSERT_GT(end, first);
                ASSERT_LE(end, last);
                for (auto p = first; p < end; ++p) EXPECT_EQ(owner[f.u_row[p]], by);
                if (end < last) {
                    EXPECT_NE(owner[f.u_row[end]], by);
                }
                for (auto p = first; p < last; ++p)
                    if (owner[f.u_row[p]] == kTop) lead_u[by].push_back(p);
                for (auto p = f.l_start[j]; p < f.l_start[j + 1]; ++p) lead_l[by].push_back(p);
                lead_pivot[by].push_back(j);
            }
            EXPECT_GT(led, 0u);
            EXPECT_EQ(split.lead_u, lead_u);
            EXPECT_EQ(split.lead_l, lead_l);
            EXPECT_EQ(split.lead_pivot, lead_pivot);
            ASSERT_EQ(split.group_of.size(), n);
            ASSERT_EQ(split.l_top_start.size(), n);
            for (std::size_t j = 0; j < n; ++j) {
                ASSERT_NE(owner[j], SIZE_MAX - 1) << "column " << j << " in no group";
                EXPECT_EQ(split.group_of[j], owner[j] == kTop ? groups : owner[j]);
                if (owner[j] == kTop) continue;
                for (auto p = f.u_start[j]; p < f.u_start[j + 1]; ++p)
                    ASSERT_EQ(owner[f.u_row[p]], owner[j])
                        << "column " << j << " reads " << f.u_row[p];
                // its own group's rows first, then the top's, from l_top_start on
                for (auto p = f.l_start[j]; p < f.l_start[j + 1]; ++p)
                    ASSERT_EQ(owner[f.l_row[p]], p < split.l_top_start[j] ? owner[j] : kTop)
                        << "column " << j << " writes " << f.l_row[p];
            }
        }
    }
}

// The factors made on several threads, or in shares by a team of 2 or 3 processes (with the
// pattern made by the team too), are the one thread's to the bit; a weight vector outside
// the convergent region is found so by all of them.
TEST(PathSums, FactorsInSharesAreTheOneThreadsBits) {
    const auto g = testing::grid_graph(14, 14, 5);
    const auto features = graph::compute_features(g, {"travel_time", "turn_left", "turn_uturn"});
    Eigen::VectorXd ec, tc, free_ec, free_tc;
    graph::costs(features, (Eigen::VectorXd(3) << 0.3, 1.0, 2.0).finished(), ec, tc);
    graph::costs(features, Eigen::VectorXd::Zero(3), free_ec, free_tc);  // every move weighs 1
    const auto pattern = std::make_shared<const FactorPattern>(g);
    const PathSums one(pattern, ec, tc, 1);
    ASSERT_TRUE(one.convergent());
    ASSERT_FALSE(PathSums(pattern, free_ec, free_tc, 1).convergent());
    auto expect_same = [&](const PathSums& other, const std::string& how) {
        ASSERT_TRUE(other.convergent()) << how;
        const auto a = one.factors<double>(), b = other.factors<double>();
        EXPECT_EQ(a.position, b.position) << how;
        EXPECT_EQ(a.l, b.l) << how;
        EXPECT_EQ(a.u, b.u) << how;
        EXPECT_EQ(a.inverse_diag, b.inverse_diag) << how;
        EXPECT_EQ(one.move_weights(), other.move_weights()) << how;
        EXPECT_EQ(one.double_factors_complete(), other.double_factors_complete()) << how;
    };
    for (const int threads : {2, 3}) {
        expect_same(PathSums(pattern, ec, tc, threads), std::to_string(threads) + " threads");
        EXPECT_FALSE(PathSums(pattern, free_ec, free_tc, threads).convergent());
    }
    // the team makes three patterns at once: all edges (nested dissection's has fewer
    // entries), the first half (COLAMD's has) and all again
    std::vector<std::vector<char>> active(3, std::vector<char>(g.num_edges(), 1));
    std::fill(active[1].begin() + g.num_edges() / 2, active[1].end(), 0);
    const auto half_pattern = std::make_shared<const FactorPattern>(g, &active[1]);
    const PathSums half(half_pattern, ec, tc, 1);
    ASSERT_EQ(pattern->ordering(), FactorPattern::Ordering::nested_dissection);
    ASSERT_EQ(half_pattern->ordering(), FactorPattern::Ordering::colamd);
    for (const int processes : {2, 3}) {
        const ThreadTeam team(processes);
        const auto n = static_cast<std::size_t>(processes);
        std::vector<std::unique_ptr<const PathSums>> sums(n), halves(n), thirds(n);
        std::vector<char> diverged(n);
        std::vector<std::vector<FactorPattern::Ordering>> orderings(n);
        std::vector<std::thread> run;
        for (int r = 0; r < processes; ++r)
            run.emplace_back([&, r] {
                const auto& member = team.member(r);
                const auto shared = FactorPattern::made_by(member, g, active);
                const auto me = static_cast<std::size_t>(r);
                orderings[me] = {shared[0]->ordering(), shared[1]->ordering(),
                                 shared[2]->ordering()};
                sums[me] = std::make_unique<const PathSums>(shared[0], ec, tc, 1, &member);
                halves[me] = std::make_unique<const PathSums>(shared[1], ec, tc, 1, &member);
                thirds[me] = std::make_unique<const PathSums>(shared[2], ec, tc, 1, &member);
                diverged[me] = !PathSums(shared[0], free_ec, free_tc, 1, &member).convergent();
            });
        for (auto& t : run) t.join();
        for (std::size_t r = 0; r < n; ++r) {
            const auto how = "process " + std::to_string(r) + " of " + std::to_string(processes);
            expect_same(*sums[r], how);
            expect_same(*thirds[r], how + ", the third pattern");
            EXPECT_TRUE(diverged[r]) << how;
            EXPECT_EQ(orderings[r], (std::vector{pattern->ordering(), half_pattern->ordering(),
                                                 pattern->ordering()}))
                << how;
            const auto a = half.factors<double>(), b = halves[r]->factors<double>();
            EXPECT_EQ(a.position, b.position) << how << ", half the edges";
            EXPECT_EQ(a.l, b.l) << how << ", half the edges";
            EXPECT_EQ(a.u, b.u) << how << ", half the edges";
        }
    }
}

// The two orderings made at once (on two threads, or nested dissection's on a set's owner
// and COLAMD's on a process the sets leave free) keep the pattern one thread makes, both
// where nested dissection's has fewer entries (all edges of the grid) and where COLAMD's has
// (half of them): the same ordering and factors to the bit.
TEST(FactorPattern, BothOrderingsAtOnceKeepTheOneThreadsPattern) {
    const auto g = testing::grid_graph(14, 14, 5);
    const auto features = graph::compute_features(g, {"travel_time", "turn_left", "turn_uturn"});
    Eigen::VectorXd ec, tc;
    graph::costs(features, (Eigen::VectorXd(3) << 0.3, 1.0, 2.0).finished(), ec, tc);
    std::vector<std::vector<char>> active(2, std::vector<char>(g.num_edges(), 1));
    std::fill(active[1].begin() + g.num_edges() / 2, active[1].end(), 0);
    std::vector<std::shared_ptr<const FactorPattern>> alone;
    for (const auto& edges : active)
        alone.push_back(std::make_shared<const FactorPattern>(g, &edges));
    ASSERT_EQ(alone[0]->ordering(), FactorPattern::Ordering::nested_dissection);
    ASSERT_EQ(alone[1]->ordering(), FactorPattern::Ordering::colamd);
    auto expect_same = [&](std::size_t i, const FactorPattern& other, const std::string& how) {
        EXPECT_EQ(other.ordering(), alone[i]->ordering()) << how;
        EXPECT_EQ(other.factor_entries(), alone[i]->factor_entries()) << how;
        const PathSums mine(alone[i], ec, tc, 1);
        const PathSums theirs(std::shared_ptr<const FactorPattern>(&other, [](auto*) {}), ec, tc,
                              1);
        const auto a = mine.factors<double>(), b = theirs.factors<double>();
        EXPECT_EQ(a.position, b.position) << how;
        EXPECT_EQ(a.l_start, b.l_start) << how;
        EXPECT_EQ(a.u_row, b.u_row) << how;
        EXPECT_EQ(a.l, b.l) << how;
        EXPECT_EQ(a.u, b.u) << how;
    };
    for (std::size_t i = 0; i < active.size(); ++i)
        expect_same(i, FactorPattern(g, &active[i], FactorPattern::Ordering::fewest_entries, 2),
                    "two threads, set " + std::to_string(i));
    // one set on 2 and 3 processes (a helper each), both sets on 3 (the first one helped) and
    // on 4 (both)
    for (const auto& [processes, sets] :
         std::vector<std::pair<int, std::size_t>>{{2, 1}, {3, 1}, {2, 2}, {3, 2}, {4, 2}}) {
        const ThreadTeam team(processes);
        const std::span<const std::vector<char>> these(active.data(), sets);
        std::vector<std::vector<std::shared_ptr<const FactorPattern>>> made(
            static_cast<std::size_t>(processes));
        std::vector<std::thread> run;
        for (int r = 0; r < processes; ++r)
            run.emplace_back([&, r] {
                made[static_cast<std::size_t>(r)] =
                    FactorPattern::made_by(team.member(r), g, these);
            });
        for (auto& t : run) t.join();
        for (int r = 0; r < processes; ++r)
            for (std::size_t i = 0; i < sets; ++i)
                expect_same(i, *made[static_cast<std::size_t>(r)][i],
                            std::to_string(sets) + " sets on " + std::to_string(processes) +
                                " processes, process " + std::to_string(r) + ", set " +
                                std::to_string(i));
    }
}

// The reverse pass in shares (the top first, then a group per thread or per process of a
// team of 2 or 3) gives the one thread's move counts to the bit, from any seeds (it is linear
// in them), with both orderings.
// At the edge of the convergent region the first pivot that is not positive is one of the
// last, which a team makes in turns (the top): every process finds the one thread's verdict
// on both sides of the edge, and the one thread's factors where it converges.
TEST(PathSums, TeamsFindTheEdgeOfTheConvergentRegionAsOneThreadDoes) {
    const auto g = testing::grid_graph(14, 14, 5);
    const auto features = graph::compute_features(g, {"travel_time", "turn_left", "turn_uturn"});
    const Eigen::VectorXd theta = (Eigen::VectorXd(3) << 0.3, 1.0, 2.0).finished();
    const auto pattern = std::make_shared<const FactorPattern>(g);
    auto sums = [&](double scale, const Team* team) {
        Eigen::VectorXd ec, tc;
        graph::costs(features, scale * theta, ec, tc);
        return std::make_unique<const PathSums>(pattern, ec, tc, 1, team);
    };
    // the edge, by bisection on the scale of the weights (0: every move weighs 1)
    double out = 0, in = 1;
    ASSERT_FALSE(sums(out, nullptr)->convergent());
    ASSERT_TRUE(sums(in, nullptr)->convergent());
    for (int i = 0; i < 60; ++i)
        (sums((out + in) / 2, nullptr)->convergent() ? in : out) = (out + in) / 2;
    const auto one = sums(in, nullptr);
    for (const int processes : {2, 3}) {
        const ThreadTeam team(processes);
        const auto n = static_cast<std::size_t>(processes);
        std::vector<char> outside(n);
        std::vector<std::unique_ptr<const PathSums>> inside(n);
        std::vector<std::thread> run;
        for (int r = 0; r < processes; ++r)
            run.emplace_back([&, r] {
                const auto me = static_cast<std::size_t>(r);
                outside[me] = !sums(out, &team.member(r))->convergent();
                inside[me] = sums(in, &team.member(r));
            });
        for (auto& t : run) t.join();
        for (std::size_t r = 0; r < n; ++r) {
            const auto how = "process " + std::to_string(r) + " of " + std::to_string(processes);
            EXPECT_TRUE(outside[r]) << how;
            ASSERT_TRUE(inside[r]->convergent()) << how;
            EXPECT_EQ(inside[r]->factors<double>().l, one->factors<double>().l) << how;
            EXPECT_EQ(inside[r]->factors<double>().u, one->factors<double>().u) << how;
            EXPECT_EQ(inside[r]->factors<long double>().l, one->factors<long double>().l) << how;
        }
    }
}

TEST(PathSums, MoveCountsInSharesAreTheOneThreadsBits) {
    using O = FactorPattern::Ordering;
    const auto g = testing::grid_graph(14, 14, 5);
    const auto features = graph::compute_features(g, {"travel_time", "turn_left", "turn_uturn"});
    Eigen::VectorXd ec, tc;
    graph::costs(features, (Eigen::VectorXd(3) << 0.3, 1.0, 2.0).finished(), ec, tc);
    for (const auto ordering : {O::colamd, O::nested_dissection}) {
        const auto pattern = std::make_shared<const FactorPattern>(g, nullptr, ordering);
        const PathSums one(pattern, ec, tc, 1);
        ASSERT_TRUE(one.convergent());
        auto seeds = one.zero_seeds();
        std::mt19937 rng(3);
        std::uniform_real_distribution<double> value(-1, 1);
        for (auto* v : {&seeds.l, &seeds.u, &seeds.pivot})
            for (auto& x : *v) x = value(rng);
        std::vector<double> want;
        one.move_counts(seeds, want);
        ASSERT_GT(std::count_if(want.begin(), want.end(), [](double c) { return c != 0; }),
                  static_cast<std::ptrdiff_t>(g.num_transitions() / 2));
        for (const int threads : {2, 3}) {
            std::vector<double> got;
            one.move_counts(seeds, got, threads);
            EXPECT_EQ(got, want) << threads << " threads";
        }
        for (const int processes : {2, 3}) {
            // the top's pass in turns has columns to pass between the processes
            ASSERT_GE(pattern->split(static_cast<std::size_t>(processes)).top.size(), 8u);
            const ThreadTeam team(processes);
            std::vector<std::vector<double>> got(static_cast<std::size_t>(processes));
            std::vector<std::thread> run;
            for (int r = 0; r < processes; ++r)
                run.emplace_back([&, r] {
                    const auto& member = team.member(r);
                    const PathSums sums(pattern, ec, tc, 1, &member);
                    sums.move_counts(seeds, got[static_cast<std::size_t>(r)], 1, &member);
                });
            for (auto& t : run) t.join();
            for (int r = 0; r < processes; ++r)
                EXPECT_EQ(got[static_cast<std::size_t>(r)], want)
                    << "process " << r << " of " << processes;
        }
    }
}

template <typename Scalar>
void expect_pairs_equal_the_dense_inverse_and_the_solve() {
    const Grid grid;
    const auto& [g, ec, tc, inverse] = grid;
    const PathSums sums(g, ec, tc);
    const Scalar s = 8;  // a scale, as RouteModel::log_partition uses
    for (std::uint32_t to = 0; to < g.num_edges(); to += 3) {
        BasicBlock<Scalar> col(g.num_edges(), 1);
        col(to, 0) = s;
        sums.solve(col);
        for (std::uint32_t from = 0; from < g.num_edges(); ++from) {
            const auto [g_from, g_to] =
                sums.from_and_to(graph::EdgeIndex(from), graph::EdgeIndex(to), s);
            EXPECT_EQ(g_from, col(from, 0));
            EXPECT_EQ(g_to, col(to, 0));
            const double want = 8 * inverse(from, to);
            EXPECT_NEAR(static_cast<double>(g_from), want, 1e-12 * std::abs(want));
        }
    }
}

TEST(PathSums, PairsEqualTheDenseInverseAndTheColumnSolve) {
    expect_pairs_equal_the_dense_inverse_and_the_solve<double>();
    expect_pairs_equal_the_dense_inverse_and_the_solve<long double>();
}

// sum over destinations and their origins of c log(G(o, d) / G(d, d)), from a dense inverse
double dense_log_partitions(
    const graph::RoadGraph& g, const Eigen::VectorXd& ec, const Eigen::VectorXd& tc,
    const std::vector<std::pair<std::uint32_t, std::vector<std::pair<std::uint32_t, double>>>>&
        dests) {
    const auto n = static_cast<Eigen::Index>(g.num_edges());
    const Eigen::MatrixXd inverse =
        (Eigen::MatrixXd::Identity(n, n) - dense_m(g, ec, tc)).partialPivLu().inverse();
    double sum = 0;
    for (const auto& [d, origins] : dests)
        for (const auto& [o, c] : origins) sum += c * std::log(inverse(o, d) / inverse(d, d));
    return sum;
}

// The joint solves in blocks (wide for nested dissection, narrow for COLAMD, several blocks
// each, destinations and origins in no order) against the dense inverse, and the move counts
// from their seeds against central differences of the dense value in each move's cost.
TEST(PathSums, JointLogPartitionsAndMoveCountsEqualTheDenseInverse) {
    using O = FactorPattern::Ordering;
    const auto g = testing::grid_graph(7, 7, 13);
    Eigen::VectorXd ec, tc;
    learned_costs(g, ec, tc);
    const std::uint32_t n = g.num_edges();
    std::vector<std::pair<std::uint32_t, std::vector<std::pair<std::uint32_t, double>>>> dests;
    for (std::uint32_t i = 0; i < 45; ++i) {
        const std::uint32_t d = (37 * i + 5) % n;
        std::vector<std::pair<std::uint32_t, double>> origins;
        for (std::uint32_t m = 0; m <= i % 3; ++m)
            if (const std::uint32_t o = (53 * i + 17 * m + 3) % n; o != d)
                origins.push_back({o, 1.0 + m});
        dests.push_back({d, origins});
    }
    const double want = dense_log_partitions(g, ec, tc, dests);
    for (const auto ordering : {O::colamd, O::nested_dissection})
        for (const double shift : {1.0, 1e100}) {
            const PathSums sums(std::make_shared<const FactorPattern>(g, nullptr, ordering), ec,
                                tc);
            ASSERT_TRUE(sums.convergent());
            std::vector<PathSums::JointDestination> joint;
            for (const auto& [d, origins] : dests) joint.push_back({graph::EdgeIndex(d), origins});
            auto seeds = sums.zero_seeds();
            const auto got = sums.add_log_partitions(joint, shift, 1e-300, seeds);
            ASSERT_EQ(got.size(), dests.size());
            double sum = 0;
            for (const auto& value : got) {
                ASSERT_TRUE(value.has_value());
                sum += *value;
            }
            EXPECT_NEAR(sum, want, 1e-12 * std::abs(want));
            std::vector<double> counts;
            sums.move_counts(seeds, counts);
            ASSERT_EQ(counts.size(), g.num_transitions());
            const double h = 1e-5;
            for (std::size_t t = 0; t < g.num_transitions(); t += 7) {
                Eigen::VectorXd up = tc, down = tc;
                up[static_cast<Eigen::Index>(t)] += h, down[static_cast<Eigen::Index>(t)] -= h;
                // out[t] = m(t) d sum / d m(t) = -d sum / d cost(t)
                const double fd = (dense_log_partitions(g, ec, down, dests) -
                                   dense_log_partitions(g, ec, up, dests)) /
                                  (2 * h);
                EXPECT_NEAR(counts[t], fd, 1e-6 * std::abs(fd) + 1e-8) << "move " << t;
            }
        }
}

// The lanes of the joint destinations (Likelihood): for nested dissection's wide blocks, whole
// runs of 32 by position dealt out in turn, then the rest cut into one nearly equal piece per
// lane (each lane's last block); for COLAMD's narrow ones, runs of 4 dealt out in turn.
TEST(PathSums, JointLanesAreWholeRunsInTurnAndThenOnePieceEach) {
    using O = FactorPattern::Ordering;
    const auto g = testing::grid_graph(7, 7, 13);
    Eigen::VectorXd ec, tc;
    learned_costs(g, ec, tc);
    ASSERT_GE(g.num_edges(), 100u);
    std::vector<graph::EdgeIndex> dests;
    for (std::uint32_t e = 0; e < 100; ++e) dests.emplace_back((e * 37) % 100);  // no order
    for (const auto ordering : {O::colamd, O::nested_dissection}) {
        const PathSums sums(std::make_shared<const FactorPattern>(g, nullptr, ordering), ec, tc);
        const auto& position = sums.factors<double>().position;
        std::vector<std::size_t> by_position(dests.size());
        std::iota(by_position.begin(), by_position.end(), 0);
        std::sort(by_position.begin(), by_position.end(), [&](auto a, auto b) {
            return position[dests[a].value()] < position[dests[b].value()];
        });
        for (const std::size_t lanes : {2, 3}) {
            const auto lane = sums.joint_lanes(dests, lanes);
            std::vector<std::uint32_t> want(100);
            if (ordering == O::colamd) {
                for (std::size_t i = 0; i < 100; ++i) want[i] = i / 4 % lanes;
            } else if (lanes == 2) {  // 64 in two runs, then 18 and 18
                for (std::size_t i = 0; i < 100; ++i) want[i] = i < 64 ? i / 32 : (i - 64) / 18;
            } else {  // 96 in three runs, then 2, 1 and 1
                for (std::size_t i = 0; i < 100; ++i)
                    want[i] = i < 96 ? i / 32 : i < 98 ? 0 : i - 97;
            }
            for (std::size_t i = 0; i < 100; ++i)
                EXPECT_EQ(lane[by_position[i]], want[i])
                    << "destination " << i << " by position, " << lanes << " lanes";
        }
    }
}

TEST(PathSums, ConvergentExactlyWhenTheSpectralRadiusIsBelowOne) {
    // every movement of the grid allowed (U-turns too): small weights make cycles free
    const auto g = testing::grid_graph(3, 3, 5);
    const auto f = graph::compute_features(g, kFeatures);
    const Eigen::VectorXd base = (Eigen::VectorXd(5) << 0.05, 0.001, 0.3, 0.2, 0.5).finished();
    int below = 0, above = 0;
    for (double s = 0.02; s < 3; s *= 1.15) {
        Eigen::VectorXd ec, tc;
        graph::costs(f, base * s, ec, tc);
        const double rho = spectral_radius(dense_m(g, ec, tc));
        if (std::abs(rho - 1) < 1e-6) continue;  // too close to call in floating point
        const PathSums sums(g, ec, tc);
        EXPECT_EQ(sums.convergent(), rho < 1) << "scale " << s << " rho " << rho;
        (rho < 1 ? below : above) += 1;
    }
    EXPECT_GT(below, 3);  // the sweep crosses the boundary
    EXPECT_GT(above, 3);
}

TEST(PathSums, EdgesOutsideTheActivePartCannotMakeItDiverge) {
    const auto g = testing::grid_graph(2, 3, 7);
    const auto f = graph::compute_features(g, kFeatures);
    Eigen::VectorXd ec, tc;
    graph::costs(f, Eigen::VectorXd::Constant(5, 1e-4), ec, tc);  // every cycle almost free
    EXPECT_FALSE(PathSums(g, ec, tc).convergent());
    // keep one edge and its reverse: their loop a -> b -> a costs 2e-4 per lap, unless the
    // U-turns are dropped with the other edges; a single edge has no cycle at all
    std::vector<char> active(g.num_edges(), 0);
    active[0] = 1;
    const PathSums one(g, ec, tc, &active);
    EXPECT_TRUE(one.convergent());
    LongBlock x(g.num_edges(), 1);
    x(0, 0) = 1;
    one.solve(x);
    EXPECT_EQ(x(0, 0), 1.0L);  // G(0, 0) = 1: no path leaves edge 0 and comes back
}

TEST(PathSums, FactorsBelowTheDoubleRangeAreMadeInLongDouble) {
    // Every move costs about 80, so the fill entries between far edges of a 6 x 6 grid (sums
    // over paths of ten moves and more) fall below 1e-300: the factors in doubles would lose
    // them and, with them, the far entries of G that the Extended solves must keep. G itself
    // by Eigen's dense LU in long double (its entries reach down to about e^-2000).
    const auto g = testing::grid_graph(6, 6, 3);
    const auto f = graph::compute_features(g, kFeatures);
    Eigen::VectorXd ec, tc;
    graph::costs(f, (Eigen::VectorXd(5) << 0.2, 0.8, 2.0, 1.0, 4.0).finished(), ec, tc);
    ec.array() += 80;
    const auto n = static_cast<Eigen::Index>(g.num_edges());
    using LongMatrix = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;
    LongMatrix a = LongMatrix::Identity(n, n);
    for (std::uint32_t k = 0; k < g.num_edges(); ++k)
        for (auto t = g.first_out()[k]; t < g.first_out()[k + 1]; ++t) {
            const auto to = g.transition_targets()[t];
            a(k, to) -= std::exp(-(static_cast<long double>(tc[t]) + ec[to]));
        }
    const LongMatrix inverse = a.partialPivLu().inverse();
    ASSERT_LT(inverse.minCoeff(), 1e-600L);  // the test's premise: G far below doubles

    const PathSums sums(g, ec, tc);
    ASSERT_TRUE(sums.convergent());
    EXPECT_FALSE(sums.double_factors_complete());
    BasicBlock<Extended> cols(g.num_edges(), 4);
    for (std::size_t c = 0; c < 4; ++c) cols(11 * c + 5, c) = Extended(1);
    sums.solve(cols);
    for (std::size_t c = 0; c < 4; ++c)
        for (Eigen::Index k = 0; k < n; ++k) {
            const long double want = inverse(k, static_cast<Eigen::Index>(11 * c + 5));
            const long double got = static_cast<long double>(log(cols(k, c)));
            EXPECT_NEAR(got, std::log(want), 1e-11L) << "G(" << k << ", " << 11 * c + 5 << ")";
        }
}

TEST(MoveCost, BoundsTheSpectralRadiusForEveryWeight) {
    for (unsigned seed : {1u, 2u}) {
        const auto g = testing::grid_graph(3, 4, seed);
        auto f = maxent::model_features(g, kFeatures, maxent::convergent_move_cost(g));
        // rho of the 0/1 transition matrix, from the eigenvalues
        Eigen::VectorXd zero_e = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(g.num_edges()));
        Eigen::VectorXd zero_t =
            Eigen::VectorXd::Zero(static_cast<Eigen::Index>(g.num_transitions()));
        const double rho_a = spectral_radius(dense_m(g, zero_e, zero_t));
        ASSERT_GT(rho_a, 1);
        EXPECT_GE(f.move_cost, std::log(rho_a) + 0.1 - 1e-9);
        EXPECT_LE(f.move_cost, std::log(rho_a) + 0.1 + 0.01);  // and not much more
        // theta = 0, the worst case: rho(M) = exp(-move cost) rho(A) <= exp(-0.1)
        Eigen::VectorXd ec, tc;
        graph::costs(f, Eigen::VectorXd::Zero(5), ec, tc);
        EXPECT_LE(spectral_radius(dense_m(g, ec, tc)), std::exp(-0.1) + 1e-9);
        EXPECT_TRUE(PathSums(g, ec, tc).convergent());
    }
}

}  // namespace
}  // namespace routepref::maxent
