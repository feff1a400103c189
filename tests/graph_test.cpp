#include <gtest/gtest.h>

#include <functional>
#include <limits>
#include <random>

#include "graph/edge_search.hpp"
#include "graph/features.hpp"
#include "graph/fingerprint.hpp"
#include "graph/landmarks.hpp"
#include "graph/shortest_path.hpp"
#include "tests/test_graphs.hpp"
#include "tests/tiny_graph.hpp"

namespace routepref::graph {
namespace {

using testing::parse_tiny_graph;

// a T junction:     N
//                   |
//          W ------ C ------ E
constexpr const char* kTee = R"(
junction W 0 0
junction C 100 0
junction E 200 0
junction N 100 100
edge wc W C speed=10 class=primary lanes=2
edge cw C W
edge ce C E class=highway.residential_link light=1
edge cn C N speed=5 length=150
edge nc N C
turn wc ce
turn wc cn
turn wc cw
turn nc cw
turn nc ce right   # stated explicitly
)";

TEST(TinyGraph, ParsesEdgesTransitionsAndTurnClasses) {
    const RoadGraph g = parse_tiny_graph(kTee);
    ASSERT_EQ(g.num_edges(), 5u);
    ASSERT_EQ(g.num_transitions(), 5u);
    const EdgeIndex wc = *g.find_edge("wc"), cn = *g.find_edge("cn"), ce = *g.find_edge("ce");
    EXPECT_DOUBLE_EQ(g.length_m(wc), 100.0);
    EXPECT_DOUBLE_EQ(g.travel_time_s(wc), 10.0);
    EXPECT_DOUBLE_EQ(g.length_m(cn), 150.0);
    EXPECT_EQ(g.road_class(ce), RoadClass::residential);
    EXPECT_TRUE(g.traffic_light(ce));
    EXPECT_EQ(g.lanes(wc), 2);
    EXPECT_EQ(g.turn(*g.find_transition(wc, ce)), TurnClass::straight);
    EXPECT_EQ(g.turn(*g.find_transition(wc, cn)), TurnClass::left);
    EXPECT_NEAR(g.turn_angle_deg(*g.find_transition(wc, cn)), 90.0, 1e-12);
    EXPECT_EQ(g.turn(*g.find_transition(wc, *g.find_edge("cw"))), TurnClass::uturn);
    EXPECT_EQ(g.turn(*g.find_transition(*g.find_edge("nc"), *g.find_edge("cw"))), TurnClass::right);
    EXPECT_FALSE(g.find_transition(cn, wc).has_value());
    // in-CSR lists exactly the transitions whose target is the edge
    for (std::size_t e = 0; e < g.num_edges(); ++e)
        for (auto i = g.first_in()[e]; i < g.first_in()[e + 1]; ++i)
            EXPECT_EQ(g.transition_target(TransitionIndex(g.in_transitions()[i])).value(), e);
}

TEST(TinyGraph, ErrorsNameTheLine) {
    try {
        parse_tiny_graph("junction A 0 0\njunction B 1 x\n");
        FAIL() << "expected an error";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("line 2"), std::string::npos) << e.what();
    }
}

TEST(Features, ValuesFollowTheirDefinitions) {
    const RoadGraph g = parse_tiny_graph(kTee);
    const FeatureMatrices f =
        compute_features(g, {"travel_time", "turn_left", "length", "class_primary",
                             "time_residential", "traffic_light", "lanes", "turn_uturn"});
    ASSERT_EQ(f.edge_columns, (std::vector<int>{0, 2, 3, 4, 5, 6}));
    ASSERT_EQ(f.transition_columns, (std::vector<int>{1, 7}));
    const auto wc = g.find_edge("wc")->value(), ce = g.find_edge("ce")->value();
    EXPECT_DOUBLE_EQ(f.edge(wc, 0), 10.0);
    EXPECT_DOUBLE_EQ(f.edge(wc, 1), 100.0);
    EXPECT_DOUBLE_EQ(f.edge(wc, 2), 1.0);
    EXPECT_DOUBLE_EQ(f.edge(ce, 2), 0.0);
    EXPECT_DOUBLE_EQ(f.edge(ce, 3), 100.0 / 13.89);
    EXPECT_DOUBLE_EQ(f.edge(wc, 3), 0.0);
    EXPECT_DOUBLE_EQ(f.edge(ce, 4), 1.0);
    EXPECT_DOUBLE_EQ(f.edge(wc, 5), 2.0);
    const auto left = g.find_transition(*g.find_edge("wc"), *g.find_edge("cn"))->value();
    EXPECT_DOUBLE_EQ(f.transition(left, 0), 1.0);
    EXPECT_DOUBLE_EQ(f.transition(left, 1), 0.0);
    EXPECT_THROW(compute_features(g, {"no_such_feature"}), std::invalid_argument);
    EXPECT_THROW(compute_features(g, {"length", "length"}), std::invalid_argument);

    Eigen::VectorXd theta(8), ec, tc;
    theta << 1, 2, 0.5, 0, 0, 0, 0, 3;
    costs(f, theta, ec, tc);
    EXPECT_DOUBLE_EQ(ec[wc], 10.0 + 50.0);
    EXPECT_DOUBLE_EQ(tc[left], 2.0);
}

TEST(Geometry, TurnClassThresholds) {
    EXPECT_EQ(turn_class_from_angle(0), TurnClass::straight);
    EXPECT_EQ(turn_class_from_angle(29.9), TurnClass::straight);
    EXPECT_EQ(turn_class_from_angle(45), TurnClass::left);
    EXPECT_EQ(turn_class_from_angle(-140), TurnClass::right);
    EXPECT_EQ(turn_class_from_angle(179), TurnClass::uturn);
    EXPECT_NEAR(haversine_m({13.4, 52.5}, {13.4, 52.6}), 11119.5, 1.0);
}

// Brute force: the cheapest of all edge-simple paths (with non-negative costs an optimal
// path never repeats an edge).
double brute_force_cost(const RoadGraph& g, const Eigen::VectorXd& ec, const Eigen::VectorXd& tc,
                        std::uint32_t from, std::uint32_t to) {
    double best = std::numeric_limits<double>::infinity();
    std::vector<bool> used(g.num_edges(), false);
    std::function<void(std::uint32_t, double)> dfs = [&](std::uint32_t e, double cost) {
        if (cost >= best) return;
        if (e == to) {
            best = cost;
            return;
        }
        used[e] = true;
        for (auto t = g.first_out()[e]; t < g.first_out()[e + 1]; ++t) {
            const auto a = g.transition_targets()[t];
            if (!used[a]) dfs(a, cost + tc[t] + ec[a]);
        }
        used[e] = false;
    };
    dfs(from, 0);
    return best;
}

TEST(ShortestPath, EqualsBruteForceWithTurnCosts) {
    const RoadGraph g = testing::grid_graph(3, 3, 7);
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(0.0, 5.0);
    for (int round = 0; round < 20; ++round) {
        Eigen::VectorXd ec(g.num_edges()), tc(g.num_transitions());
        for (auto& c : ec) c = u(rng);
        for (auto& c : tc) c = u(rng) * (round % 2);  // half the rounds without turn costs
        const auto from = static_cast<std::uint32_t>(rng() % g.num_edges());
        const auto to = static_cast<std::uint32_t>(rng() % g.num_edges());
        const auto p = shortest_path(g, ec, tc, EdgeIndex(from), EdgeIndex(to));
        ASSERT_TRUE(p);
        EXPECT_NEAR(p->cost, brute_force_cost(g, ec, tc, from, to), 1e-9);
        // the reported cost is the cost of the reported path
        double again = 0;
        for (std::size_t i = 1; i < p->edges.size(); ++i) {
            const auto t = g.find_transition(p->edges[i - 1], p->edges[i]);
            ASSERT_TRUE(t);
            again += tc[t->value()] + ec[p->edges[i].value()];
        }
        EXPECT_NEAR(again, p->cost, 1e-9);
        EXPECT_EQ(p->edges.front().value(), from);
        EXPECT_EQ(p->edges.back().value(), to);
    }
}

// Edge and transition costs drawn uniformly from [0, 5).
std::pair<Eigen::VectorXd, Eigen::VectorXd> random_costs(const RoadGraph& g, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 5.0);
    Eigen::VectorXd ec(g.num_edges()), tc(g.num_transitions());
    for (auto& c : ec) c = u(rng);
    for (auto& c : tc) c = u(rng);
    return {ec, tc};
}

TEST(EdgeSearch, BackwardDistancesAreCostsToTheStart) {
    const RoadGraph g = testing::grid_graph(3, 3, 7);
    const auto [ec, tc] = random_costs(g, 5);
    EdgeSearch backward(g, EdgeSearch::Direction::backward);
    for (std::uint32_t start = 0; start < g.num_edges(); start += 5) {
        backward.start_at(EdgeIndex(start));
        backward.run([&](std::uint32_t t, std::uint32_t a) { return tc[t] + ec[a]; },
                     [](std::uint32_t) { return 0.0; },
                     [](EdgeIndex, double) { return EdgeSearch::Next::expand; });
        for (std::uint32_t v = 0; v < g.num_edges(); ++v)
            EXPECT_NEAR(backward.distance(EdgeIndex(v)), brute_force_cost(g, ec, tc, v, start),
                        1e-9);
    }
}

TEST(Landmarks, BoundsAreAdmissibleAndExactAtTheLandmarks) {
    const RoadGraph g = testing::grid_graph(3, 3, 7);
    const auto [ec, tc] = random_costs(g, 13);
    const Landmarks lm(g, ec, tc, 4);
    ASSERT_EQ(lm.edges().size(), 4u);
    const auto n = g.num_edges();
    std::vector<double> truth(n * n);  // truth[v * n + t] = d(v, t)
    for (std::uint32_t v = 0; v < n; ++v)
        for (std::uint32_t t = 0; t < n; ++t) truth[v * n + t] = brute_force_cost(g, ec, tc, v, t);
    for (std::uint32_t from = 0; from < n; from += 3)
        for (std::uint32_t to = 0; to < n; ++to)
            for (int active : {1, 4}) {
                const auto h = lm.towards(EdgeIndex(from), EdgeIndex(to), active);
                for (std::uint32_t v = 0; v < n; ++v)
                    EXPECT_LE(h(EdgeIndex(v)), truth[v * n + to]) << v << " -> " << to;
            }
    // from a landmark L, d(L, t) - d(L, L) is the whole cost: the bound is exact up to floats
    for (auto l : lm.edges())
        for (std::uint32_t to = 0; to < n; ++to) {
            const double want = truth[l.value() * n + to];
            EXPECT_NEAR(lm.towards(l, EdgeIndex(to), 4)(l), want, 1e-6 * (1 + want)) << to;
        }
}

TEST(Landmarks, EdgesOutsideTheLandmarksComponentGetNoFalseBound) {
    // bc leaves the component {ab, ba} for good; cb only enters it
    const RoadGraph g = parse_tiny_graph(R"(
junction A 0 0
junction B 100 0
junction C 200 0
edge ab A B
edge ba B A
edge bc B C
edge cb C B
turn ab ba
turn ba ab
turn ab bc
turn cb ba
)");
    const Eigen::VectorXd ec = Eigen::VectorXd::Constant(g.num_edges(), 2.0);
    const Eigen::VectorXd tc = Eigen::VectorXd::Constant(g.num_transitions(), 0.5);
    const Landmarks lm(g, ec, tc, 8);
    EXPECT_EQ(lm.edges().size(), 2u);  // no more landmarks than the component has edges
    const auto n = g.num_edges();
    for (std::uint32_t from = 0; from < n; ++from)
        for (std::uint32_t to = 0; to < n; ++to) {
            const auto h = lm.towards(EdgeIndex(from), EdgeIndex(to));
            for (std::uint32_t v = 0; v < n; ++v)
                EXPECT_LE(h(EdgeIndex(v)), brute_force_cost(g, ec, tc, v, to)) << v << " " << to;
        }
    // d(ab, ba) = 2.5 is bounded exactly from the landmark ab (or ba, then d(ab, ba) - 0)
    const auto ab = *g.find_edge("ab"), ba = *g.find_edge("ba");
    EXPECT_NEAR(lm.towards(ab, ba)(ab), 2.5, 1e-6);
}

TEST(Landmarks, AStarEqualsDijkstraWithTurnCosts) {
    const RoadGraph g = testing::grid_graph(8, 8, 3);
    const auto [ec, tc] = random_costs(g, 17);
    const Landmarks lm(g, ec, tc);
    for (std::uint32_t from = 0; from < g.num_edges(); from += 11)
        for (std::uint32_t to = 0; to < g.num_edges(); to += 7) {
            const auto plain = shortest_path(g, ec, tc, EdgeIndex(from), EdgeIndex(to));
            const auto astar = shortest_path(g, ec, tc, EdgeIndex(from), EdgeIndex(to),
                                             lm.towards(EdgeIndex(from), EdgeIndex(to)));
            ASSERT_EQ(plain.has_value(), astar.has_value());
            if (plain) {
                EXPECT_NEAR(plain->cost, astar->cost, 1e-9);
            }
        }
}

TEST(Components, OneWayStreetSplitsComponents) {
    const RoadGraph g = parse_tiny_graph(R"(
junction A 0 0
junction B 100 0
junction C 200 0
edge ab A B
edge ba B A
edge bc B C
turn ab ba
turn ba ab
turn ab bc
)");
    const Components c = strong_components(g);
    EXPECT_EQ(c.count, 2u);
    EXPECT_EQ(c.largest_size, 2u);
    EXPECT_EQ(c.component[g.find_edge("ab")->value()], 0u);
    EXPECT_EQ(c.component[g.find_edge("bc")->value()], 1u);
}

// The store knows a network by its fingerprint: every part of the content a model depends on
// must change it, and nothing else may.
TEST(Fingerprint, ChangesWithEveryPartOfTheContentAndOnlyWithIt) {
    const std::string base = graph::fingerprint(parse_tiny_graph(kTee));
    EXPECT_EQ(graph::fingerprint(parse_tiny_graph(kTee)), base);  // same text, same print
    auto changed = [&](const std::string& from, const std::string& to) {
        std::string text = kTee;
        const auto at = text.find(from);
        EXPECT_NE(at, std::string::npos) << from;
        text.replace(at, from.size(), to);
        return graph::fingerprint(parse_tiny_graph(text));
    };
    EXPECT_NE(changed("turn nc ce right", "turn nc ce left"), base);             // a turn class
    EXPECT_NE(changed("turn wc cw\n", ""), base);                                // a transition
    EXPECT_NE(changed("edge cn C N speed=5", "edge cn C N speed=6"), base);      // a speed
    EXPECT_NE(changed("length=150", "length=151"), base);                        // a length
    EXPECT_NE(changed("class=primary lanes=2", "class=primary lanes=3"), base);  // lanes
    EXPECT_NE(changed("light=1", "light=0"), base);                              // a light
    EXPECT_NE(changed("class=primary", "class=secondary"), base);                // a class
    EXPECT_EQ(changed("# stated explicitly", "# a comment"), base);              // not content
}

}  // namespace
}  // namespace routepref::graph
