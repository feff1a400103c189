// Trips of 300+ edges on a netgenerate 100x100 grid: Z at the origin is far below what a
// double can hold (cost ~ 4000), so the loss and gradient must come from the scaled passes,
// and must still be finite and consistent with the shortest path.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "graph/shortest_path.hpp"
#include "importers/sumo_net.hpp"
#include "maxent/likelihood.hpp"

namespace routepref::maxent {
namespace {

using graph::TurnClass;

// A boustrophedon: straight on to the end of the row, two lefts, straight back, two rights...
Trip snake(const graph::RoadGraph& g, std::uint32_t start, std::size_t min_edges) {
    Trip trip{{start}};
    bool left = true;
    auto next = [&](std::uint32_t e, TurnClass want) -> std::optional<std::uint32_t> {
        for (auto t = g.first_out()[e]; t < g.first_out()[e + 1]; ++t)
            if (g.turn(graph::TransitionIndex(t)) == want) return g.transition_targets()[t];
        return std::nullopt;
    };
    while (trip.edges.size() < min_edges) {
        const auto e = trip.edges.back();
        if (auto s = next(e, TurnClass::straight)) {
            trip.edges.push_back(*s);
            continue;
        }
        const TurnClass turn = left ? TurnClass::left : TurnClass::right;
        auto a = next(e, turn);
        if (!a) break;
        auto b = next(*a, turn);
        if (!b) break;
        trip.edges.push_back(*a);
        trip.edges.push_back(*b);
        left = !left;
    }
    return trip;
}

TEST(LongTrips, GridTripsOfThreeHundredEdgesGiveFiniteLossAndGradient) {
    const auto dir = std::filesystem::temp_directory_path() / "routepref_long_trips";
    std::filesystem::create_directories(dir);
    const auto net = (dir / "grid100.net.xml").string();
    if (!std::filesystem::exists(net)) {
        const std::string cmd =
            "SUMO_HOME=/usr/share/sumo netgenerate --grid --grid.number 100 "
            "--grid.length 200 --default.lanenumber 1 --no-internal-links -o " +
            net + " > /dev/null 2>&1";
        ASSERT_EQ(std::system(cmd.c_str()), 0) << "netgenerate failed (run scripts/setup.sh)";
    }
    importers::Diagnostics diag;
    const auto g = importers::read_sumo_net(net, {}, diag);
    ASSERT_EQ(g.num_edges(), 39600u);

    // start at the south-west corner on an edge that runs east along the border
    std::uint32_t start = 0;
    double best_y = 1e300, best_x = 1e300;
    for (std::uint32_t e = 0; e < g.num_edges(); ++e) {
        const auto s = g.shape_xy(graph::EdgeIndex(e));
        if (std::abs(s.front().y - s.back().y) > 1 || s.back().x <= s.front().x) continue;
        if (s.front().y < best_y - 1 || (s.front().y < best_y + 1 && s.front().x < best_x))
            best_y = s.front().y, best_x = s.front().x, start = e;
    }
    std::vector<Trip> trips = {snake(g, start, 320)};
    ASSERT_GE(trips[0].edges.size(), 300u);

    const std::vector<std::string> names = {"travel_time", "length", "turn_left", "turn_right",
                                            "turn_uturn"};
    const auto f = graph::compute_features(g, names);
    Eigen::VectorXd theta(5);
    theta << 1.0, 0.01, 2.0, 1.0, 5.0;  // ~16 per edge: Z(origin) ~ exp(-1400)
    const Likelihood lik(g, f, trips);
    const Evaluation ev = lik.evaluate(theta);
    ASSERT_FALSE(ev.diverged);
    EXPECT_TRUE(std::isfinite(ev.nll));
    EXPECT_TRUE(ev.gradient.allFinite());
    EXPECT_EQ(ev.scaled_destinations, 1u);  // the shared LU would underflow here

    // Oracle: -log Z(o, d) lies between the shortest path cost minus a little mass and
    // the shortest path cost itself.
    Eigen::VectorXd ec, tc;
    graph::costs(f, theta, ec, tc);
    const auto sp = graph::shortest_path(g, ec, tc, graph::EdgeIndex(trips[0].edges.front()),
                                         graph::EdgeIndex(trips[0].edges.back()));
    ASSERT_TRUE(sp);
    EXPECT_GT(sp->cost, 745.0);  // exp(-cost) is below the smallest double
    const Eigen::VectorXd obs = path_features(g, f, trips[0].edges);
    const double neg_log_z = theta.dot(obs) - ev.nll;
    EXPECT_LE(neg_log_z, sp->cost + 1e-9);
    EXPECT_GE(neg_log_z, sp->cost - 50);
    // the observed snake is far costlier than the shortest route: NLL is large and positive
    EXPECT_GT(ev.nll, 100);
}

}  // namespace
}  // namespace routepref::maxent
