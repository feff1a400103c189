// The lattice of matching/hmm against brute force: every path through a small random lattice
// enumerated, its log score summed by hand. And the graph's bounded search against
// Bellman-Ford on a random grid.
#include "matching/hmm.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "graph/edge_search.hpp"
#include "tests/test_graphs.hpp"

namespace routepref::matching {
namespace {

constexpr double kNegInf = -std::numeric_limits<double>::infinity();

struct Random {
    std::vector<std::vector<double>> emission;  // [step][candidate]
    std::vector<std::vector<double>> trans;     // [step][i * width + j], step >= 1
};

Random random_lattice(unsigned seed, std::size_t steps) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-4, 0);
    Random r;
    for (std::size_t k = 0; k < steps; ++k) {
        const std::size_t w = 1 + rng() % 3;
        r.emission.push_back({});
        for (std::size_t j = 0; j < w; ++j) r.emission.back().push_back(u(rng));
        r.trans.push_back({});
        if (k == 0) continue;
        for (std::size_t i = 0; i < r.emission[k - 1].size() * w; ++i)
            r.trans.back().push_back(rng() % 4 == 0 ? kNegInf : u(rng));  // some impossible
    }
    return r;
}

TEST(Lattice, ViterbiAndPosteriorsMatchEveryPathEnumerated) {
    for (unsigned seed = 1; seed <= 30; ++seed) {
        const auto r = random_lattice(seed, 5);
        Lattice lattice(r.emission[0]);
        std::size_t steps = 1;
        for (std::size_t k = 1; k < r.emission.size(); ++k) {
            lattice.add_step(r.emission[k]);
            for (std::size_t i = 0; i < r.emission[k - 1].size(); ++i)
                for (std::size_t j = 0; j < r.emission[k].size(); ++j)
                    lattice.transition(i, j) = r.trans[k][i * r.emission[k].size() + j];
            if (!lattice.advance()) break;
            ++steps;
        }
        ASSERT_EQ(lattice.steps(), steps);
        // brute force over the first `steps` steps
        std::vector<std::size_t> path(steps, 0), best_path;
        double best = kNegInf, z = 0;
        std::vector<std::vector<double>> mass(steps);
        for (std::size_t k = 0; k < steps; ++k) mass[k].assign(r.emission[k].size(), 0.0);
        std::vector<std::pair<std::vector<std::size_t>, double>> all;
        for (;;) {
            double s = r.emission[0][path[0]];
            for (std::size_t k = 1; k < steps; ++k)
                s += r.trans[k][path[k - 1] * r.emission[k].size() + path[k]] +
                     r.emission[k][path[k]];
            if (s > best) best = s, best_path = path;
            all.emplace_back(path, s);
            std::size_t k = steps;  // next path, last step fastest
            while (k-- > 0 && ++path[k] == r.emission[k].size()) path[k] = 0;
            if (k == static_cast<std::size_t>(-1)) break;
        }
        ASSERT_GT(best, kNegInf) << "seed " << seed;
        for (const auto& [p, s] : all) z += std::exp(s - best);
        for (const auto& [p, s] : all)
            for (std::size_t k = 0; k < steps; ++k) mass[k][p[k]] += std::exp(s - best) / z;
        const auto chosen = lattice.best_path();
        EXPECT_EQ(chosen, best_path) << "seed " << seed;
        double expected = 0;
        for (std::size_t k = 0; k < steps; ++k) expected += mass[k][chosen[k]];
        EXPECT_NEAR(lattice.mean_posterior(chosen), expected / static_cast<double>(steps), 1e-12)
            << "seed " << seed;
    }
}

TEST(Lattice, AStepNoCandidateCanReachIsRemoved) {
    const double e[] = {-1.0, -2.0};
    Lattice lattice(e);
    lattice.add_step(e);  // every transition left impossible
    EXPECT_FALSE(lattice.advance());
    EXPECT_EQ(lattice.steps(), 1u);
    lattice.add_step(e);
    lattice.transition(1, 0) = -0.5;
    ASSERT_TRUE(lattice.advance());
    EXPECT_TRUE(lattice.reachable(1, 0));
    EXPECT_FALSE(lattice.reachable(1, 1));
    EXPECT_EQ(lattice.best_path(), (std::vector<std::size_t>{1, 0}));
    EXPECT_NEAR(lattice.mean_posterior({1, 0}), 1.0, 1e-15);  // the only path
}

TEST(EdgeSearch, BoundedSearchSettlesGoalsAtBellmanFordDistances) {
    const auto g = testing::grid_graph(6, 7, 3);
    const auto first_out = g.first_out();
    const auto targets = g.transition_targets();
    const auto cost = [&](std::uint32_t, std::uint32_t a) {
        return g.length_m(graph::EdgeIndex(a));
    };
    graph::EdgeSearch search(g);
    std::mt19937 rng(5);
    for (int trial = 0; trial < 20; ++trial) {
        const graph::EdgeIndex from(rng() % g.num_edges());
        // Bellman-Ford from the end of `from`: its successors at the cost of moving onto them
        std::vector<double> d(g.num_edges(), graph::EdgeSearch::kInf);
        for (auto t = first_out[from.value()]; t < first_out[from.value() + 1]; ++t)
            d[targets[t]] = std::min(d[targets[t]], cost(t, targets[t]));
        for (std::size_t round = 0; round < g.num_edges(); ++round)
            for (std::uint32_t e = 0; e < g.num_edges(); ++e)
                for (auto t = first_out[e]; t < first_out[e + 1]; ++t)
                    d[targets[t]] = std::min(d[targets[t]], d[e] + cost(t, targets[t]));
        std::vector<graph::EdgeIndex> goals;
        for (int k = 0; k < 3; ++k) goals.push_back(graph::EdgeIndex(rng() % g.num_edges()));
        const double bound = 400;
        graph::search_to_goals(search, from, cost, bound, goals);
        for (auto goal : goals)
            if (d[goal.value()] <= bound)  // settled within the bound: exact
                EXPECT_NEAR(search.distance(goal), d[goal.value()], 1e-9);
            else  // beyond: at best a tentative label, never below the truth
                EXPECT_GE(search.distance(goal), d[goal.value()] - 1e-9);
    }
}

}  // namespace
}  // namespace routepref::matching
