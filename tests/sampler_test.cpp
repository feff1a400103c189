// The loop-free option of the sampler: with costs low enough that exact draws often circle a
// block, loop-free draws never use an edge twice and still join origin to destination.
#include "maxent/sampler.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include "graph/features.hpp"
#include "tests/test_graphs.hpp"

namespace routepref::maxent {
namespace {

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
