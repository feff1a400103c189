// Trips of 300+ edges on a netgenerate 100x100 grid: Z at the origin is far below what a
// double can hold (-log Z of about 1,000 and 10,000), so the loss and gradient must come
// from the Extended solves (maxent/extended.hpp), and must equal an independent reference (scaled
// passes, tests/reference_passes.hpp) to 1e-9.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "graph/shortest_path.hpp"
#include "importers/sumo_net.hpp"
#include "maxent/likelihood.hpp"
#include "tests/reference_passes.hpp"

namespace routepref::maxent {
namespace {

using graph::TurnClass;

// A boustrophedon: straight on to the end of the row, two lefts, straight back, two rights...
Trip snake(const graph::RoadGraph& g, std::uint32_t start, std::size_t min_edges) {
    Trip trip{{graph::EdgeIndex(start)}};
    bool left = true;
    auto next = [&](graph::EdgeIndex e, TurnClass want) -> std::optional<graph::EdgeIndex> {
        for (auto t = g.first_out()[e.value()]; t < g.first_out()[e.value() + 1]; ++t)
            if (g.turn(graph::TransitionIndex(t)) == want)
                return graph::EdgeIndex(g.transition_targets()[t]);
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

// netgenerate's 100 x 100 grid, made once per machine; each process writes its own file and
// renames it into place, so tests running side by side never read half a network.
graph::RoadGraph grid100() {
    const auto dir = std::filesystem::temp_directory_path() / "routepref_long_trips";
    std::filesystem::create_directories(dir);
    const auto net = dir / "grid100.net.xml";
    if (!std::filesystem::exists(net)) {
        const auto part = dir / ("grid100." + std::to_string(::getpid()) + ".net.xml");
        const std::string cmd =
            "SUMO_HOME=/usr/share/sumo netgenerate --grid --grid.number 100 "
            "--grid.length 200 --default.lanenumber 1 --no-internal-links -o " +
            part.string() + " > /dev/null 2>&1";
        if (std::system(cmd.c_str()) != 0)
            throw std::runtime_error("netgenerate failed (run scripts/setup.sh)");
        std::filesystem::rename(part, net);
    }
    importers::Diagnostics diag;
    return importers::read_sumo_net(net.string(), {}, diag);
}

class LongTrips : public ::testing::TestWithParam<double> {};

// The edge at the south-west corner that runs east along the border.
std::uint32_t south_west_corner(const graph::RoadGraph& g) {
    std::uint32_t start = 0;
    double best_y = 1e300, best_x = 1e300;
    for (std::uint32_t e = 0; e < g.num_edges(); ++e) {
        const auto s = g.shape_xy(graph::EdgeIndex(e));
        if (std::abs(s.front().y - s.back().y) > 1 || s.back().x <= s.front().x) continue;
        if (s.front().y < best_y - 1 || (s.front().y < best_y + 1 && s.front().x < best_x))
            best_y = s.front().y, best_x = s.front().x, start = e;
    }
    return start;
}

// Expects ev to equal the reference passes' loss and gradient for the trips (to 1e-9);
// returns the smallest log Z.
double expect_reference(const graph::RoadGraph& g, const graph::FeatureMatrices& f,
                        const std::vector<std::string>& names, const Eigen::VectorXd& theta,
                        const std::vector<Trip>& trips, const Evaluation& ev);

TEST_P(LongTrips, EqualTheScaledReferenceFarBelowTheDoubleRange) {
    const auto g = grid100();
    ASSERT_EQ(g.num_edges(), 39600u);

    const std::uint32_t start = south_west_corner(g);
    // a snake of 320 edges, its first 200 and its first 4 (other destinations, the same
    // origin): one block whose two long trips need Extended values and whose short one does not,
    // so that the block is solved in both
    std::vector<Trip> trips = {snake(g, start, 320)};
    ASSERT_GE(trips[0].edges.size(), 300u);
    trips.push_back({{trips[0].edges.begin(), trips[0].edges.begin() + 200}});
    trips.push_back({{trips[0].edges.begin(), trips[0].edges.begin() + 4}});

    const std::vector<std::string> names = {"travel_time", "length", "turn_left", "turn_right",
                                            "turn_uturn"};
    const auto f = graph::compute_features(g, names);
    Eigen::VectorXd theta(5);
    theta << 1.0, 0.01, 2.0, 1.0, 5.0;  // about 16 per edge
    theta *= GetParam();
    const Likelihood lik(g, f, trips);
    const Evaluation ev = lik.evaluate(theta);
    ASSERT_FALSE(ev.diverged);
    EXPECT_EQ(ev.extended_blocks, 1u);  // doubles would underflow here
    const double min_log_z = expect_reference(g, f, names, theta, trips, ev);
    std::cerr << "-log Z down to " << -min_log_z << ", blocks in Extended: " << ev.extended_blocks
              << "\n";
    // -log Z of about 1,000 (theta x 0.7) and 10,000 (x 7): far beyond e^-745
    EXPECT_GT(-min_log_z, 700 * GetParam());
}

// Trips of 150 to 190 edges (-log Z about 165) are solved jointly (likelihood.cpp: solves
// restricted to what their edges reach, one reverse pass of the factorisation), nothing in
// Extended, and must equal the reference too.
TEST(LongTrips, JointSolvesOfHundredsOfEdgesEqualTheScaledReference) {
    const auto g = grid100();
    std::vector<Trip> trips;  // from the corner: along the border, then snaking back
    for (std::size_t length : {150u, 170u, 190u})
        trips.push_back(snake(g, south_west_corner(g), length));
    const std::vector<std::string> names = {"travel_time", "length", "turn_left", "turn_right",
                                            "turn_uturn"};
    const auto f = graph::compute_features(g, names);
    Eigen::VectorXd theta(5);
    theta << 0.2, 0.002, 0.4, 0.2, 1.0;
    const Evaluation ev = Likelihood(g, f, trips).evaluate(theta);
    ASSERT_FALSE(ev.diverged);
    EXPECT_EQ(ev.extended_blocks, 0u);
    const double min_log_z = expect_reference(g, f, names, theta, trips, ev);
    std::cerr << "-log Z down to " << -min_log_z << "\n";
    EXPECT_GT(-min_log_z, 150);
}

double expect_reference(const graph::RoadGraph& g, const graph::FeatureMatrices& f,
                        const std::vector<std::string>& names, const Eigen::VectorXd& theta,
                        const std::vector<Trip>& trips, const Evaluation& ev) {
    double nll = 0, min_log_z = 0;
    Eigen::VectorXd grad = Eigen::VectorXd::Zero(theta.size());
    for (const auto& trip : trips) {
        const auto ref = testing::reference_passes(g, f, theta, {trip.edges.front().value()},
                                                   trip.edges.back().value());
        const double log_z = ref.log_z[trip.edges.front().value()];
        min_log_z = std::min(min_log_z, log_z);
        // the trip's features, counted here: every edge entered and every move taken
        Eigen::VectorXd obs = Eigen::VectorXd::Zero(theta.size());
        for (std::size_t i = 1; i < trip.edges.size(); ++i) {
            obs[0] += g.travel_time_s(graph::EdgeIndex(trip.edges[i]));
            obs[1] += g.length_m(graph::EdgeIndex(trip.edges[i]));
            const auto t = g.find_transition(graph::EdgeIndex(trip.edges[i - 1]),
                                             graph::EdgeIndex(trip.edges[i]));
            if (!t) {
                ADD_FAILURE() << "a trip's move is not a transition";
                return 0;
            }
            const auto turn = g.turn(*t);
            obs[2] += turn == TurnClass::left, obs[3] += turn == TurnClass::right;
            obs[4] += turn == TurnClass::uturn;
        }
        nll += theta.dot(obs) + log_z;
        grad += obs - ref.expected;
    }
    EXPECT_NEAR(ev.nll, nll, 1e-9 * std::abs(nll));
    for (Eigen::Index j = 0; j < grad.size(); ++j)
        EXPECT_NEAR(ev.gradient[j], grad[j], 1e-9 * grad.cwiseAbs().maxCoeff()) << names[j];
    return min_log_z;
}

// Beyond even long double's range (-log Z above about 11,355): Extended values have exponents
// of their own, so the loss and gradient must still equal the reference.
TEST(LongTripsBeyondLongDouble, EqualTheScaledReference) {
    const auto g = grid100();
    const std::vector<std::string> names = {"travel_time"};
    const auto f = graph::compute_features(g, names);
    // corner to corner: about 200 edges of 14.4 s; 5 per second makes -log Z about 14,000
    std::uint32_t a = 0, b = 0;
    double lo = 1e300, hi = -1e300;
    for (std::uint32_t e = 0; e < g.num_edges(); ++e) {
        const auto p = g.shape_xy(graph::EdgeIndex(e)).front();
        if (p.x + p.y < lo) lo = p.x + p.y, a = e;
        if (p.x + p.y > hi) hi = p.x + p.y, b = e;
    }
    Eigen::VectorXd ec, tc;
    const Eigen::VectorXd theta = Eigen::VectorXd::Constant(1, 5.0);
    graph::costs(f, theta, ec, tc);
    const auto path = graph::shortest_path(g, ec, tc, graph::EdgeIndex(a), graph::EdgeIndex(b));
    ASSERT_TRUE(path);
    ASSERT_GT(path->cost, 12000);
    std::vector<Trip> trips = {{}};
    trips[0].edges = path->edges;
    const Evaluation ev = Likelihood(g, f, trips).evaluate(theta);
    ASSERT_FALSE(ev.diverged);
    EXPECT_EQ(ev.out_of_range, 0u);
    EXPECT_EQ(ev.extended_blocks, 1u);

    const auto ref = testing::reference_passes(g, f, theta, {a}, b);
    ASSERT_LT(ref.log_z[a], -11355);
    double observed = 0;
    for (std::size_t i = 1; i < path->edges.size(); ++i)
        observed += g.travel_time_s(path->edges[i]);
    const double nll = theta[0] * observed + ref.log_z[a];
    EXPECT_NEAR(ev.nll, nll, 1e-9 * std::abs(nll));
    const double grad = observed - ref.expected[0];
    EXPECT_NEAR(ev.gradient[0], grad, 1e-9 * std::max(1.0, std::abs(grad)));
}

INSTANTIATE_TEST_SUITE_P(Grid100, LongTrips, ::testing::Values(0.7, 7.0), [](const auto& info) {
    return info.param < 1 ? "MinusLogZAbout1000" : "MinusLogZAbout10000";
});

}  // namespace
}  // namespace routepref::maxent
