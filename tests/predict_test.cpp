#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>

#include "maxent/likelihood.hpp"
#include "predict/destination.hpp"
#include "predict/evaluation.hpp"
#include "predict/route_model.hpp"
#include "tests/reference_passes.hpp"
#include "tests/test_graphs.hpp"

namespace routepref::predict {
namespace {

using graph::EdgeIndex;

const std::vector<std::string> kFeatures = {"travel_time", "length",     "traffic_light",
                                            "turn_left",   "turn_right", "turn_uturn"};

struct Fixture {
    graph::RoadGraph g = testing::grid_graph(2, 3, 21);
    graph::FeatureMatrices f = graph::compute_features(g, kFeatures);
    Eigen::VectorXd theta = (Eigen::VectorXd(6) << 0.3, 0.004, 0.6, 1.0, 0.7, 1.5).finished();
    RouteModel model{g, f, theta};
};

// Every path from o ending at the first visit of d, pruned below 1e-20 of the best weight.
std::vector<std::pair<std::vector<EdgeIndex>, double>> enumerate(const RouteModel& m, EdgeIndex o,
                                                                 EdgeIndex d) {
    const auto& g = m.graph();
    const double best = m.most_likely(o, d)->cost;
    std::vector<std::pair<std::vector<EdgeIndex>, double>> paths;
    std::vector<EdgeIndex> path = {o};
    std::function<void(double)> dfs = [&](double cost) {
        if (cost > best + std::log(1e20)) return;
        const auto e = path.back();
        if (e == d) {
            paths.emplace_back(path, cost);
            return;
        }
        for (auto t = g.first_out()[e.value()]; t < g.first_out()[e.value() + 1]; ++t) {
            const auto a = g.transition_targets()[t];
            path.push_back(EdgeIndex(a));
            dfs(cost + m.transition_cost()[t] + m.edge_cost()[a]);
            path.pop_back();
        }
    };
    dfs(0);
    return paths;
}

TEST(RouteModel, EnumeratedPathProbabilitiesSumToOneAndTheBestIsTheMostLikely) {
    Fixture fx;
    for (auto [o, d] : {std::pair{0u, 9u}, std::pair{3u, 13u}, std::pair{12u, 1u}}) {
        const auto paths = enumerate(fx.model, EdgeIndex(o), EdgeIndex(d));
        ASSERT_GT(paths.size(), 100u);
        double sum = 0, best_p = 0;
        std::vector<EdgeIndex> best_path;
        for (const auto& [p, cost] : paths) {
            const double prob = fx.model.probability(p);
            EXPECT_NEAR(prob, std::exp(-cost - fx.model.log_partition(EdgeIndex(o), EdgeIndex(d))),
                        1e-12);
            sum += prob;
            if (prob > best_p) best_p = prob, best_path = p;
        }
        EXPECT_NEAR(sum, 1.0, 1e-9);
        EXPECT_EQ(fx.model.most_likely(EdgeIndex(o), EdgeIndex(d))->edges, best_path);

        // next-edge probabilities at the origin: the enumerated mass of each first move
        std::map<std::uint32_t, double> first_move;
        for (const auto& [p, cost] : paths) first_move[p[1].value()] += fx.model.probability(p);
        double total = 0;
        for (const auto& [a, prob] : fx.model.next_edge_probabilities(EdgeIndex(o), EdgeIndex(d))) {
            EXPECT_NEAR(prob, first_move[a.value()], 1e-9);
            total += prob;
        }
        EXPECT_NEAR(total, 1.0, 1e-12);
    }
}

// The most probable next edge at each edge of a route is the first move carrying the most
// enumerated mass from there to the route's end.
TEST(RouteModel, MostProbableNextEdgesAreTheEnumeratedHeaviestFirstMoves) {
    Fixture fx;
    const auto route = fx.model.most_likely(EdgeIndex(12), EdgeIndex(1))->edges;
    ASSERT_GE(route.size(), 3u);
    const auto next = fx.model.most_probable_next_edges(route);
    ASSERT_EQ(next.size(), route.size() - 1);
    for (std::size_t i = 0; i + 1 < route.size(); ++i) {
        std::map<std::uint32_t, double> first_move;
        for (const auto& [p, cost] : enumerate(fx.model, route[i], route.back()))
            if (p.size() > 1) first_move[p[1].value()] += fx.model.probability(p);
        const auto heaviest =
            std::max_element(first_move.begin(), first_move.end(),
                             [](const auto& a, const auto& b) { return a.second < b.second; });
        EXPECT_EQ(next[i], EdgeIndex(heaviest->first)) << "at " << i;
    }
}

// Next-edge accuracy on trips that are the fastest routes: the fastest continuation is right at
// every choice (1 exactly), the choices are the route edges with two or more ways on, and the
// model's accuracy is the share where its heaviest next move is the one taken.
TEST(Evaluation, NextEdgesCountEveryChoiceOfTheTrueRoutes) {
    Fixture fx;
    const auto tt = graph::compute_features(fx.g, {"travel_time"});
    const RouteModel fastest(fx.g, tt, Eigen::VectorXd::Ones(1));
    std::vector<maxent::Trip> trips;
    for (auto [o, d] : {std::pair{0u, 9u}, std::pair{3u, 13u}, std::pair{12u, 1u}})
        trips.push_back({fastest.most_likely(EdgeIndex(o), EdgeIndex(d))->edges});
    std::size_t choices = 0;
    double model_right = 0;
    for (const auto& t : trips)
        for (std::size_t i = 0; i + 1 < t.edges.size(); ++i) {
            const auto moves = fx.model.next_edge_probabilities(t.edges[i], t.edges.back());
            if (moves.size() < 2) continue;
            ++choices;
            const auto best = std::max_element(
                moves.begin(), moves.end(), [](auto& a, auto& b) { return a.second < b.second; });
            model_right += best->first == t.edges[i + 1];
        }
    ASSERT_GT(choices, 3u);
    const auto m = evaluate_next_edges(fx.g, fx.model, fastest, trips);
    ASSERT_EQ(m.size(), 2u);
    EXPECT_EQ(m[0].method, "model");
    EXPECT_EQ(m[1].method, "fastest");
    EXPECT_EQ(m[0].choices, choices);
    EXPECT_EQ(m[1].choices, choices);
    EXPECT_EQ(m[1].accuracy, 1.0);
    EXPECT_DOUBLE_EQ(m[0].accuracy, model_right / static_cast<double>(choices));
}

TEST(RouteModel, AlternativesAreDistinctAndCarryTheirProbability) {
    Fixture fx;
    const auto alts = fx.model.alternatives(EdgeIndex(0), EdgeIndex(9), 5, 7);
    // two routes carry 99.8 % of the mass here; the rest are rarely drawn
    ASSERT_GE(alts.size(), 2u);
    ASSERT_LE(alts.size(), 5u);
    // the leading alternatives are the most probable routes of the enumeration, in order
    auto paths = enumerate(fx.model, EdgeIndex(0), EdgeIndex(9));
    std::sort(paths.begin(), paths.end(),
              [](const auto& a, const auto& b) { return a.second < b.second; });
    for (std::size_t i = 0; i < 2; ++i) EXPECT_EQ(alts[i].edges, paths[i].first) << i;
    EXPECT_EQ(alts[0].edges, fx.model.most_likely(EdgeIndex(0), EdgeIndex(9))->edges);
    for (std::size_t i = 0; i < alts.size(); ++i) {
        EXPECT_NEAR(alts[i].probability, fx.model.probability(alts[i].edges), 1e-12);
        EXPECT_EQ(alts[i].edges.front(), EdgeIndex(0));
        EXPECT_EQ(alts[i].edges.back(), EdgeIndex(9));
        for (std::size_t j = 0; j < i; ++j) EXPECT_NE(alts[i].edges, alts[j].edges);
        if (i > 1) {
            EXPECT_LE(alts[i].probability, alts[i - 1].probability);
        }
    }
}

TEST(RouteModel, AStarEqualsDijkstraOnLearnedCosts) {
    const auto g = testing::grid_graph(8, 8, 5);
    const auto f = graph::compute_features(g, kFeatures);
    const RouteModel m(g, f, (Eigen::VectorXd(6) << 0.2, 0.001, 0.5, 1.0, 0.3, 2.0).finished());
    for (std::uint32_t to = 1; to < g.num_edges(); to += 7) {
        const auto astar = m.most_likely(EdgeIndex(0), EdgeIndex(to));
        const auto plain = graph::shortest_path(g, m.edge_cost(), m.transition_cost(), EdgeIndex(0),
                                                EdgeIndex(to));
        ASSERT_TRUE(astar && plain);
        EXPECT_NEAR(astar->cost, plain->cost, 1e-9);
    }
}

TEST(Destinations, PosteriorEqualsEnumeratedPathsAndPassedEdgesGetNone) {
    Fixture fx;
    const auto n = fx.g.num_edges();
    std::vector<double> counts(n, 0.0);
    counts[5] = 3, counts[9] = 1;
    const auto prior = DestinationPrior::from_counts(counts, 0.5);
    DestinationPredictor pred(fx.g, fx.model.path_sums(), prior);
    // a partial trip of three edges A -> X -> B from edge 0, no U-turns
    const auto next = [&](EdgeIndex e) {
        auto t = fx.g.first_out()[e.value()];
        while (fx.g.turn(graph::TransitionIndex(t)) == graph::TurnClass::uturn) ++t;
        return EdgeIndex(fx.g.transition_targets()[t]);
    };
    const std::vector<EdgeIndex> partial = {EdgeIndex(0), next(EdgeIndex(0)),
                                            next(next(EdgeIndex(0)))};
    ASSERT_NE(partial[2], partial[0]);
    const auto p = pred.posterior(partial);
    // Oracle: Bayes over enumerated paths. P(partial | A, d) is the weight of the paths from A
    // to their first arrival at d that begin with the partial trip, over the weight of all.
    std::vector<double> expected(n, 0.0);
    double sum = 0;
    for (std::uint32_t d = 0; d < n; ++d) {
        double all = 0, begin_so = 0;
        for (const auto& [path, cost] : enumerate(fx.model, partial.front(), EdgeIndex(d))) {
            all += std::exp(-cost);
            if (path.size() >= partial.size() &&
                std::equal(partial.begin(), partial.end(), path.begin()))
                begin_so += std::exp(-cost);
        }
        expected[d] = std::exp(prior.log_prior[d]) * begin_so / all;
        sum += expected[d];
    }
    // the edges passed before the current one: no mass at all
    EXPECT_EQ(p[partial[0].value()], 0.0);
    EXPECT_EQ(p[partial[1].value()], 0.0);
    EXPECT_GT(p[partial[2].value()], 0.0);  // the trip may end where it is
    double total = 0;
    for (std::uint32_t d = 0; d < n; ++d) {
        EXPECT_NEAR(p[d], expected[d] / sum, 1e-10) << d;
        total += p[d];
    }
    EXPECT_NEAR(total, 1.0, 1e-12);
    // the origin alone gives the prior (every edge is reachable on this grid)
    const auto p0 = pred.posterior({EdgeIndex(0)});
    for (std::uint32_t d = 0; d < n; ++d) EXPECT_NEAR(p0[d], std::exp(prior.log_prior[d]), 1e-12);
    const auto areas = pred.areas(p, 150);
    double mass = 0;
    for (const auto& a : areas) mass += a.probability;
    EXPECT_NEAR(mass, 1.0, 1e-12);
    EXPECT_GE(areas.front().probability, areas.back().probability);
}

}  // namespace
}  // namespace routepref::predict
