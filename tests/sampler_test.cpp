// The sampler: exact draws follow the MaxEnt path distribution (chi-square against every path
// enumerated, costs summed by hand from the graph's arrays); with costs low enough that exact
// draws often circle a block, loop-free draws never use an edge twice and still join origin
// to destination.
#include "maxent/sampler.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>

#include "graph/features.hpp"
#include "tests/test_graphs.hpp"

namespace routepref::maxent {
namespace {

TEST(Sampler, ExactDrawsFollowTheEnumeratedPathProbabilities) {
    const auto g = testing::grid_graph(2, 3, 21);
    const double w_time = 0.3, w_left = 1.0, kappa = 0.5;  // per second, per left turn, per move
    // the same costs as the library's features, summed by hand from the graph's arrays
    const auto first_out = g.first_out();
    const auto targets = g.transition_targets();
    auto move_cost = [&](std::uint32_t t) {
        return w_time * g.travel_time_s(graph::EdgeIndex(targets[t])) +
               (g.turn(graph::TransitionIndex(t)) == graph::TurnClass::left ? w_left : 0.0) + kappa;
    };
    auto f = graph::compute_features(g, {"travel_time", "turn_left"});
    f.move_cost = kappa;
    Eigen::VectorXd ec, tc;
    graph::costs(f, (Eigen::VectorXd(2) << w_time, w_left).finished(), ec, tc);
    const PathSums sums(g, ec, tc);
    ASSERT_TRUE(sums.convergent());
    const graph::EdgeIndex o(0), d(static_cast<std::uint32_t>(g.num_edges() - 1));
    // every path from o to its first arrival at d, down to 1e-9 of the best one's weight
    std::map<std::vector<graph::EdgeIndex>, double> weight;
    std::vector<graph::EdgeIndex> path = {o};
    std::function<void(double)> dfs = [&](double cost) {
        if (cost > 40) return;  // exp(-40): far below what 20,000 draws can see
        if (path.back() == d) {
            weight[path] = std::exp(-cost);
            return;
        }
        const auto e = path.back().value();
        for (auto t = first_out[e]; t < first_out[e + 1]; ++t) {
            path.push_back(graph::EdgeIndex(targets[t]));
            dfs(cost + move_cost(t));
            path.pop_back();
        }
    };
    dfs(0);
    double z = 0;
    for (const auto& [p, w] : weight) z += w;
    LongBlock to_d;
    to_d.reset(g.num_edges(), 1);
    to_d(d.value(), 0) = 1;
    sums.solve(to_d);
    std::mt19937_64 rng(11);
    constexpr int kDraws = 20000;
    std::map<std::vector<graph::EdgeIndex>, int> drawn;
    for (int i = 0; i < kDraws; ++i) ++drawn[sample_path(g, sums, to_d, 0, o, d, rng, 1000)];
    // chi-square over the paths expected at least 5 times, the rest in one bin
    double chi2 = 0, rest_expected = 0;
    int bins = 0, rest_observed = 0;
    for (const auto& [p, w] : weight) {
        const double expected = kDraws * w / z;
        const auto it = drawn.find(p);
        const int observed = it == drawn.end() ? 0 : it->second;
        if (expected < 5) {
            rest_expected += expected, rest_observed += observed;
            continue;
        }
        chi2 += (observed - expected) * (observed - expected) / expected, ++bins;
    }
    for (const auto& [p, n] : drawn)
        if (!weight.count(p)) rest_observed += n;  // a path below the enumeration's cut
    chi2 += (rest_observed - rest_expected) * (rest_observed - rest_expected) /
            std::max(rest_expected, 1.0);
    ++bins;
    ASSERT_GE(bins, 8) << "too few paths to test";
    // the 0.999 quantile of chi-square with bins - 1 degrees of freedom (Wilson-Hilferty)
    const double k = bins - 1, zq = 3.09;
    const double limit = k * std::pow(1 - 2 / (9 * k) + zq * std::sqrt(2 / (9 * k)), 3);
    EXPECT_LT(chi2, limit) << bins << " bins";
}

bool repeats_an_edge(std::vector<graph::EdgeIndex> edges) {
    std::sort(edges.begin(), edges.end());
    return std::adjacent_find(edges.begin(), edges.end()) != edges.end();
}

TEST(Sampler, LoopFreeDrawsNeverUseAnEdgeTwice) {
    const auto g = testing::grid_graph(4, 4, 3);
    const auto f = graph::compute_features(g, {"travel_time"});
    const Eigen::VectorXd cheap = Eigen::VectorXd::Constant(1, 0.22);  // a loop costs little
    SampleOptions so;
    so.trips = 300;
    so.seed = 5;
    std::size_t exact_loops = 0;
    for (const auto& t : sample_trips(g, f, cheap, so)) exact_loops += repeats_an_edge(t.edges);
    ASSERT_GT(exact_loops, 30u) << "the costs must be low enough for exact draws to loop";
    so.loop_free = true;
    for (const auto& t : sample_trips(g, f, cheap, so)) {
        ASSERT_GE(t.edges.size(), 2u);
        EXPECT_FALSE(repeats_an_edge(t.edges));
        for (std::size_t i = 1; i < t.edges.size(); ++i)
            EXPECT_TRUE(
                g.find_transition(graph::EdgeIndex(t.edges[i - 1]), graph::EdgeIndex(t.edges[i])));
    }
}

}  // namespace
}  // namespace routepref::maxent
