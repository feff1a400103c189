// The learners of baselines/, each on a small problem where its paper's behaviour is known,
// against oracles that share no code with them: brute-force enumeration of the simple paths
// of small grids, hand counts, grid searches and finite differences.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <map>
#include <random>

#include "baselines/action.hpp"
#include "baselines/apprenticeship.hpp"
#include "baselines/birl.hpp"
#include "baselines/learch.hpp"
#include "baselines/lp.hpp"
#include "baselines/markov.hpp"
#include "baselines/mmp.hpp"
#include "baselines/mwal.hpp"
#include "baselines/optv.hpp"
#include "baselines/planning.hpp"
#include "maxent/move_cost.hpp"
#include "maxent/sampler.hpp"
#include "tests/test_graphs.hpp"

namespace routepref::baselines {
namespace {

using graph::EdgeIndex;

const std::vector<std::string> kFeatures = {"travel_time", "class_residential", "turn_left",
                                            "turn_right"};

// Every path from o that ends at its first visit of d and uses no edge twice (with costs >= 0
// the least-cost route is one of them).
std::vector<std::vector<EdgeIndex>> simple_paths(const graph::RoadGraph& g, EdgeIndex o,
                                                 EdgeIndex d) {
    std::vector<std::vector<EdgeIndex>> out;
    std::vector<EdgeIndex> path{o};
    std::vector<bool> used(g.num_edges(), false);
    used[o.value()] = true;
    std::function<void(std::uint32_t)> dfs = [&](std::uint32_t e) {
        if (e == d.value()) {
            out.push_back(path);
            return;
        }
        for (auto t = g.first_out()[e]; t < g.first_out()[e + 1]; ++t) {
            const auto a = g.transition_targets()[t];
            if (used[a]) continue;
            used[a] = true;
            path.emplace_back(a);
            dfs(a);
            path.pop_back();
            used[a] = false;
        }
    };
    dfs(o.value());
    return out;
}

// Feature counts of a path, summed here from the matrices: edges after the first, every move.
Eigen::VectorXd counts(const graph::RoadGraph& g, const graph::FeatureMatrices& f,
                       const std::vector<EdgeIndex>& path) {
    Eigen::VectorXd c = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(f.size()));
    for (std::size_t i = 1; i < path.size(); ++i) {
        for (auto t = g.first_out()[path[i - 1].value()];
             t < g.first_out()[path[i - 1].value() + 1]; ++t)
            if (g.transition_targets()[t] == path[i].value())
                for (std::size_t j = 0; j < f.transition_columns.size(); ++j)
                    c[f.transition_columns[j]] += f.transition(t, static_cast<Eigen::Index>(j));
        for (std::size_t j = 0; j < f.edge_columns.size(); ++j)
            c[f.edge_columns[j]] += f.edge(path[i].value(), static_cast<Eigen::Index>(j));
    }
    return c;
}

struct Problem {
    graph::RoadGraph graph;
    graph::FeatureMatrices features;
    Eigen::VectorXd truth;
    std::vector<maxent::Trip> trips;  // each the unique least-cost route under `truth`
};

// Trips between random pairs of a 3 x 3 grid, each the least-cost simple path under truth,
// kept only where the runner-up costs at least 2 % more (a unique optimum with a margin).
Problem expert_problem(unsigned seed, std::size_t trips) {
    Problem p{testing::grid_graph(3, 3, seed), {}, {}, {}};
    p.features = graph::compute_features(p.graph, kFeatures);
    p.truth = Eigen::Vector4d(0.1, 3.0, 4.0, 1.0);
    std::mt19937 rng(seed);
    std::uniform_int_distribution<std::uint32_t> edge(
        0, static_cast<std::uint32_t>(p.graph.num_edges() - 1));
    for (int tries = 0; p.trips.size() < trips && tries < 100000; ++tries) {
        const EdgeIndex o(edge(rng)), d(edge(rng));
        if (o == d) continue;
        double best = INFINITY, second = INFINITY;
        std::vector<EdgeIndex> route;
        for (const auto& path : simple_paths(p.graph, o, d)) {
            const double c = p.truth.dot(counts(p.graph, p.features, path));
            if (c < best)
                second = best, best = c, route = path;
            else if (c < second)
                second = c;
        }
        if (route.size() >= 3 && second > 1.02 * best) p.trips.push_back({route});
    }
    return p;
}

TEST(Markov, NextEdgeProbabilitiesAreTheSmoothedCounts) {
    const auto g = testing::grid_graph(2, 3, 4);
    // hand-made trips through the grid: the moves of three walks, one of them twice
    std::vector<maxent::Trip> trips;
    std::mt19937 rng(3);
    for (int i = 0; i < 40; ++i) {
        std::vector<EdgeIndex> walk{EdgeIndex(static_cast<std::uint32_t>(rng() % g.num_edges()))};
        for (int s = 0; s < 5; ++s) {
            const auto e = walk.back().value();
            const auto out = g.first_out()[e + 1] - g.first_out()[e];
            walk.emplace_back(g.transition_targets()[g.first_out()[e] + rng() % out]);
        }
        trips.push_back({walk});
    }
    std::map<std::pair<std::uint32_t, std::uint32_t>, double> moves;
    std::map<std::uint32_t, double> through, ends;
    for (const auto& t : trips) {
        for (std::size_t i = 1; i < t.edges.size(); ++i) {
            moves[{t.edges[i - 1].value(), t.edges[i].value()}] += 1;
            through[t.edges[i - 1].value()] += 1;
        }
        ends[t.edges.back().value()] += 1;
        through[t.edges.back().value()] += 1;
    }
    const double alpha = 0.5;
    const auto c = count_moves(g, trips, alpha);
    const auto p = move_probabilities(g, c);
    const auto stop = stop_probabilities(g, c);
    for (std::uint32_t e = 0; e < g.num_edges(); ++e) {
        const double out = g.first_out()[e + 1] - g.first_out()[e];
        const double denominator = through[e] + alpha * (out + 1);
        double total = stop[e];
        EXPECT_NEAR(stop[e], (ends[e] + alpha) / denominator, 1e-15);
        for (auto t = g.first_out()[e]; t < g.first_out()[e + 1]; ++t) {
            const double n = moves[{e, g.transition_targets()[t]}];
            EXPECT_NEAR(p[t], (n + alpha) / denominator, 1e-15) << "move " << t;
            total += p[t];
        }
        EXPECT_NEAR(total, 1.0, 1e-12);
    }
    // the stored form gives the same model back
    const auto back = markov_from_json(g, to_json(g, c));
    EXPECT_EQ(back.moves, c.moves);
    EXPECT_EQ(back.ends, c.ends);
}

TEST(Planning, LeastCostRoutesAreTheCheapestSimplePaths) {
    const auto p = expert_problem(11, 12);
    ASSERT_GE(p.trips.size(), 12u);
    Eigen::VectorXd ec, tc;
    graph::weight_costs(p.features, p.truth, ec, tc);
    for (int threads : {1, 2}) {
        const auto routes = least_cost_routes(p.graph, ec, tc, p.trips, threads);
        for (std::size_t i = 0; i < p.trips.size(); ++i)
            EXPECT_EQ(routes[i], p.trips[i].edges) << "trip " << i << ", threads " << threads;
    }
}

// Ng & Russell's 5 x 5 grid world: four moves, each taken as chosen with probability 0.7 and in
// a random one of the four directions otherwise (off the grid: stay), reward 1 in the top
// right square, discount 0.9. The reward the LP recovers from the optimal policy peaks there.
TEST(Lp, GridWorldRewardPeaksAtTheGoal) {
    const int side = 5, n = side * side, goal = side - 1;  // row 0 is the top
    const int dr[] = {-1, 1, 0, 0}, dc[] = {0, 0, -1, 1};
    std::vector<Eigen::MatrixXd> p(4, Eigen::MatrixXd::Zero(n, n));
    for (int s = 0; s < n; ++s)
        for (int a = 0; a < 4; ++a)
            for (int m = 0; m < 4; ++m) {
                const int r = s / side + dr[m], c = s % side + dc[m];
                const int next = r < 0 || r >= side || c < 0 || c >= side ? s : r * side + c;
                p[a](s, next) += (m == a ? 0.7 : 0.0) + 0.3 / 4;
            }
    // the optimal policy by value iteration
    const double gamma = 0.9;
    Eigen::VectorXd truth = Eigen::VectorXd::Zero(n), v = Eigen::VectorXd::Zero(n);
    truth[goal] = 1;
    const auto q_values = [&](const Eigen::VectorXd& reward, const Eigen::VectorXd& value) {
        Eigen::MatrixXd q(n, 4);
        for (int a = 0; a < 4; ++a) q.col(a) = reward + gamma * p[a] * value;
        return q;
    };
    for (int i = 0; i < 2000; ++i) v = q_values(truth, v).rowwise().maxCoeff();
    std::vector<int> policy(n);
    const Eigen::MatrixXd q = q_values(truth, v);
    for (int s = 0; s < n; ++s) q.row(s).maxCoeff(&policy[s]);
    const auto reward = lp_reward(p, policy, gamma, 1.05, 1.0);
    Eigen::Index peak = 0;
    reward.maxCoeff(&peak);
    EXPECT_EQ(peak, goal);
    EXPECT_NEAR(reward[goal], 1.0, 1e-9);
    // and little anywhere else: the penalty's sparsity (states where two moves tie, such as
    // the goal's diagonal neighbour, carry what breaks the tie the way the policy does)
    EXPECT_LT((reward.cwiseAbs().sum() - reward[goal]) / (n - 1), 0.25);
    // the policy is optimal under the recovered reward (value iteration again)
    Eigen::VectorXd w = Eigen::VectorXd::Zero(n);
    for (int i = 0; i < 2000; ++i) w = q_values(reward, w).rowwise().maxCoeff();
    const Eigen::MatrixXd q2 = q_values(reward, w);
    for (int s = 0; s < n; ++s) EXPECT_GE(q2(s, policy[s]), q2.row(s).maxCoeff() - 1e-9) << s;
}

TEST(Lp, SampledTrajectoriesRecoverTheExpertsRoutes) {
    const auto p = expert_problem(5, 30);
    const auto r = lp_irl(p.graph, p.features, p.trips, {});
    ASSERT_FALSE(r.objective.empty());
    EXPECT_GT(r.theta.maxCoeff(), 0);
    // its routes agree with the expert's on most trips
    Eigen::VectorXd ec, tc;
    graph::weight_costs(p.features, r.theta, ec, tc);
    const auto routes = least_cost_routes(p.graph, ec, tc, p.trips, 1);
    std::size_t same = 0;
    for (std::size_t i = 0; i < p.trips.size(); ++i) same += routes[i] == p.trips[i].edges;
    EXPECT_GE(same, p.trips.size() * 7 / 10);
}

TEST(Projection, DistanceFallsEveryIterationAndReachesEpsilon) {
    const auto p = expert_problem(5, 30);
    ApprenticeshipOptions o;
    o.epsilon = 0.02;
    o.max_iterations = 60;
    const auto r = apprenticeship(p.graph, p.features, p.trips, o);
    ASSERT_GE(r.distance.size(), 2u);
    for (std::size_t i = 1; i < r.distance.size(); ++i)
        EXPECT_LT(r.distance[i], r.distance[i - 1]) << "iteration " << i + 1;
    EXPECT_TRUE(r.reached_epsilon);
    EXPECT_LE(r.distance.back(), o.epsilon * r.expert.norm());
    // the mixture is a distribution over the policies found
    double sum = 0;
    for (double m : r.mixture) {
        EXPECT_GE(m, 0);
        sum += m;
    }
    EXPECT_NEAR(sum, 1.0, 1e-12);
    EXPECT_EQ(r.mixture.size(), r.expectations.size());
}

TEST(MaxMargin, TheQuadraticProgrammeMatchesAGridSearch) {
    // two features: w = (cos a, sin a), a in [0, pi/2]; the margin min_j w.a_j
    std::mt19937 rng(8);
    std::uniform_real_distribution<double> u(-0.5, 2.0);
    for (int trial = 0; trial < 20; ++trial) {
        Eigen::MatrixXd a(4, 2);
        for (int i = 0; i < 4; ++i) a(i, 0) = u(rng), a(i, 1) = u(rng);
        double best = 0;
        for (int s = 0; s <= 200000; ++s) {
            const double angle = M_PI / 2 * s / 200000;
            const Eigen::Vector2d w(std::cos(angle), std::sin(angle));
            best = std::max(best, (a * w).minCoeff());
        }
        const auto [w, t] = max_margin(a);
        EXPECT_NEAR(t, best, 1e-6) << "trial " << trial;
        if (best > 0) {
            EXPECT_NEAR(w.norm(), 1.0, 1e-9);
            EXPECT_GE((a * w).minCoeff(), t - 1e-6);
        }
    }
}

TEST(MaxMargin, MarginShrinksAsPoliciesAreAddedAndReachesEpsilon) {
    const auto p = expert_problem(5, 30);
    ApprenticeshipOptions o;
    o.max_margin = true;
    o.epsilon = 0.02;
    o.max_iterations = 60;
    const auto r = apprenticeship(p.graph, p.features, p.trips, o);
    ASSERT_GE(r.distance.size(), 2u);
    // each iteration adds a constraint: the max-min can only fall
    for (std::size_t i = 1; i < r.distance.size(); ++i)
        EXPECT_LE(r.distance[i], r.distance[i - 1] + 1e-9) << "iteration " << i + 1;
    EXPECT_TRUE(r.reached_epsilon);
}

TEST(Mmp, SatisfiesItsMarginConstraintsOnSeparableData) {
    const auto p = expert_problem(7, 15);
    MmpOptions o;
    o.lambda = 1e-4;
    o.iterations = 400;
    o.step = 4;
    const auto r = max_margin_planning(p.graph, p.features, p.trips, o);
    EXPECT_LE(r.hinge, 1e-3);
    // every route z of every trip: w.f(z_i) <= w.f(z) - L_i(z), by enumeration
    double worst = -INFINITY;
    for (const auto& trip : p.trips) {
        const double demonstrated = r.theta.dot(counts(p.graph, p.features, trip.edges));
        for (const auto& z : simple_paths(p.graph, trip.edges.front(), trip.edges.back()))
            worst = std::max(worst, demonstrated - (r.theta.dot(counts(p.graph, p.features, z)) -
                                                    route_loss(p.graph, trip.edges, z, 1.0)));
    }
    EXPECT_LE(worst, 0.02);  // of a margin of 1
    // and the loss is the share of the demonstrated length left out
    const auto& t = p.trips.front().edges;
    EXPECT_DOUBLE_EQ(route_loss(p.graph, t, t, 1.0), 0.0);
    EXPECT_DOUBLE_EQ(route_loss(p.graph, t, {t.front()}, 1.0), 1.0);
}

TEST(Learch, RegressionTreeFitsAStepExactly) {
    // y = 3 where x0 > 0.5 and x1 <= 2, else -1: two splits, four leaves at most
    std::mt19937 rng(4);
    std::uniform_real_distribution<double> u(0, 4);
    Eigen::MatrixXd x(200, 3);
    Eigen::VectorXd y(200), w = Eigen::VectorXd::Ones(200);
    for (int i = 0; i < 200; ++i) {
        x(i, 0) = u(rng) / 4, x(i, 1) = u(rng), x(i, 2) = u(rng);
        y[i] = x(i, 0) > 0.5 && x(i, 1) <= 2 ? 3.0 : -1.0;
    }
    const auto tree = fit_tree(x, y, w, 3);
    for (int i = 0; i < 200; ++i) EXPECT_DOUBLE_EQ(tree(x.row(i)), y[i]) << i;
    // depth 0: the weighted mean
    w[0] = 101;
    const auto stump = fit_tree(x, y, w, 0);
    EXPECT_NEAR(stump(x.row(0)), (y.dot(w)) / w.sum(), 1e-12);
}

// The one learner with a non-linear cost, on drivers whose cost is not linear in the features:
// a left turn costs 25 s more, but only onto a residential street. LEARCH's trees can say so;
// MMP's weights cannot, and LEARCH predicts more held-out routes exactly.
TEST(Learch, LearnsACostThatIsNotLinearInTheFeatures) {
    const auto g = testing::grid_graph(3, 3, 12);
    const auto f = graph::compute_features(g, {"travel_time", "turn_left", "class_residential"});
    const auto move_cost = [&](std::uint32_t t, std::uint32_t a) {
        const bool residential = g.road_class(EdgeIndex(a)) == graph::RoadClass::residential;
        return g.travel_time_s(EdgeIndex(a)) +
               (g.turn(graph::TransitionIndex(t)) == graph::TurnClass::left && residential ? 25.0
                                                                                           : 0.0);
    };
    std::mt19937 rng(12);
    std::uniform_int_distribution<std::uint32_t> edge(
        0, static_cast<std::uint32_t>(g.num_edges() - 1));
    std::vector<maxent::Trip> train, test;
    for (int tries = 0; test.size() < 40 && tries < 100000; ++tries) {
        const EdgeIndex o(edge(rng)), d(edge(rng));
        if (o == d) continue;
        double best = INFINITY, second = INFINITY;
        std::vector<EdgeIndex> route;
        for (const auto& z : simple_paths(g, o, d)) {
            double c = 0;
            for (std::size_t i = 1; i < z.size(); ++i)
                c += move_cost(g.find_transition(z[i - 1], z[i])->value(), z[i].value());
            if (c < best)
                second = best, best = c, route = z;
            else if (c < second)
                second = c;
        }
        if (route.size() < 3 || second < 1.02 * best) continue;
        (train.size() < 80 ? train : test).push_back({route});
    }
    ASSERT_EQ(test.size(), 40u);
    const auto exact = [&](const graph::RouteCosts& c) {
        const auto routes = least_cost_routes(g, c.edge, c.transition, test, 1);
        std::size_t same = 0;
        for (std::size_t i = 0; i < test.size(); ++i) same += routes[i] == test[i].edges;
        return static_cast<double>(same) / static_cast<double>(test.size());
    };
    const auto r = learch(g, f, train, {});
    ASSERT_GE(r.hinge.size(), 2u);
    EXPECT_LT(*std::min_element(r.hinge.begin(), r.hinge.end()), r.hinge.front() / 2);
    const auto mmp = max_margin_planning(g, f, train, {});
    graph::RouteCosts linear;
    graph::weight_costs(f, mmp.theta, linear.edge, linear.transition);
    const double learch_exact = exact(r.model.costs(g, f)), mmp_exact = exact(linear);
    EXPECT_GT(learch_exact, mmp_exact);
    EXPECT_GE(learch_exact, 0.8);
    // the stored form gives the same costs back
    const auto back = learch_from_json(to_json(r.model), f.size()).costs(g, f);
    EXPECT_EQ(back.transition, r.model.costs(g, f).transition);
    // a stored tree that is not a tree is refused, not walked
    auto bad = to_json(r.model);
    bad["trees"][0]["nodes"][0][2] = 0;  // the root's left child: itself
    EXPECT_THROW(learch_from_json(bad, f.size()), std::invalid_argument);
    EXPECT_THROW(learch_from_json(to_json(r.model), f.size() + 1), std::invalid_argument);
}

TEST(Mwal, GameValueIsNonNegativeAndTheMixtureBeatsTheExpertForEveryWeight) {
    const auto p = expert_problem(5, 30);
    MwalOptions o;
    o.rounds = 200;
    const auto r = mwal(p.graph, p.features, p.trips, o);
    const double k = static_cast<double>(kFeatures.size());
    // Syed & Schapire's bound on how far below v* >= 0 the value may be, payoffs in [0, 1]
    // stretched over the range `bound` of mwal.cpp (at most 2 |mu_E - mu| + ...): generous
    const double slack = 3 * std::sqrt(2 * std::log(k) / o.rounds);
    EXPECT_GE(r.game_value, -slack);
    // the mixture's routes, found again by enumeration, against the expert's on a simplex grid
    Eigen::VectorXd expert = Eigen::VectorXd::Zero(4), mixture = Eigen::VectorXd::Zero(4);
    std::vector<std::vector<Eigen::VectorXd>> routes;  // per trip, the counts of every path
    for (const auto& trip : p.trips) {
        expert += counts(p.graph, p.features, trip.edges);
        routes.emplace_back();
        for (const auto& z : simple_paths(p.graph, trip.edges.front(), trip.edges.back()))
            routes.back().push_back(counts(p.graph, p.features, z));
    }
    for (const auto& theta : r.policies)
        for (const auto& paths : routes) {
            double best = INFINITY;
            Eigen::VectorXd chosen;
            for (const auto& c : paths)
                if (theta.dot(c) < best) best = theta.dot(c), chosen = c;
            mixture += chosen / static_cast<double>(r.policies.size());
        }
    const Eigen::VectorXd scale = expert.cwiseMax(1e-300);
    const int steps = 10;
    for (int a = 0; a <= steps; ++a)
        for (int b = 0; a + b <= steps; ++b)
            for (int c = 0; a + b + c <= steps; ++c) {
                Eigen::Vector4d w(a, b, c, steps - a - b - c);
                w /= steps;
                // on the scaled counts, as the game is played
                const double gain = w.dot((expert - mixture).cwiseQuotient(scale));
                EXPECT_GE(gain, r.game_value - 1e-9);
                EXPECT_GE(gain, -slack) << w.transpose();
            }
}

TEST(Action, GradientMatchesFiniteDifferencesAndThePolicyIsBoltzmann) {
    const auto p = expert_problem(2, 10);
    const auto& g = p.graph;
    const auto f = maxent::model_features(g, kFeatures, maxent::convergent_move_cost(g));
    const Eigen::Vector4d theta(0.05, 0.7, 0.9, 0.3);
    Eigen::VectorXd gradient;
    const double nll = action_nll(g, f, theta, p.trips, &gradient, 1);
    EXPECT_GT(nll, 0);
    for (int j = 0; j < 4; ++j) {
        const double h = 1e-6;
        Eigen::VectorXd up = theta, down = theta;
        up[j] += h, down[j] -= h;
        const double fd = (action_nll(g, f, up, p.trips, nullptr, 1) -
                           action_nll(g, f, down, p.trips, nullptr, 2)) /
                          (2 * h);
        EXPECT_NEAR(gradient[j], fd, 1e-5 * std::max(1.0, std::abs(fd))) << kFeatures[j];
    }
    // P(a | e, d) ∝ exp(-(c(e -> a) + V(a))), V by enumeration
    Eigen::VectorXd ec, tc;
    graph::costs(f, theta, ec, tc);
    const auto& trip = p.trips.front().edges;
    const auto e = trip.front(), d = trip.back();
    const auto policy = action_policy(g, f, theta, e, d);
    std::vector<double> q;
    for (auto t = g.first_out()[e.value()]; t < g.first_out()[e.value() + 1]; ++t) {
        const EdgeIndex a(g.transition_targets()[t]);
        double v = INFINITY;
        for (const auto& z : simple_paths(g, a, d)) {
            double c = 0;
            for (std::size_t i = 1; i < z.size(); ++i)
                c += tc[g.find_transition(z[i - 1], z[i])->value()] + ec[z[i].value()];
            v = std::min(v, c);
        }
        q.push_back(tc[t] + ec[a.value()] + v);
    }
    double sum = 0;
    for (double x : q) sum += std::exp(-x);
    for (std::size_t i = 0; i < q.size(); ++i) EXPECT_NEAR(policy[i], std::exp(-q[i]) / sum, 1e-12);
}

// OptV on moves drawn from its own policy with known value weights: the gradient matches
// central differences, the most likely route is the least-cost one under -log u (checked by
// enumeration), and maximum likelihood recovers the weights.
TEST(Optv, RecoversTheValueWeightsOfItsOwnPolicy) {
    const auto g = testing::grid_graph(3, 3, 8);
    const auto f = graph::compute_features(g, {"travel_time", "turn_left"});
    const OptvModel truth{Eigen::Vector2d(0.4, 1.5), Eigen::Vector2d::Ones()};
    std::mt19937_64 rng(21);
    std::uniform_int_distribution<std::uint32_t> edge(
        0, static_cast<std::uint32_t>(g.num_edges() - 1));
    std::vector<maxent::Trip> trips;
    while (trips.size() < 1500) {
        const EdgeIndex o(edge(rng)), d(edge(rng));
        if (o == d) continue;
        std::vector<EdgeIndex> walk{o};
        while (walk.back() != d && walk.size() < 200) {
            const auto p = optv_policy(g, f, truth, walk.back(), d);
            std::discrete_distribution<std::size_t> pick(p.begin(), p.end());
            walk.emplace_back(
                g.transition_targets()[g.first_out()[walk.back().value()] + pick(rng)]);
        }
        ASSERT_EQ(walk.back(), d);
        trips.push_back({walk});
    }
    // the gradient
    const OptvModel at{Eigen::Vector2d(0.3, 0.9), Eigen::Vector2d(50.0, 2.0)};
    Eigen::VectorXd gradient;
    optv_nll(g, f, at, trips, &gradient, 2);
    for (int j = 0; j < 2; ++j) {
        OptvModel up = at, down = at;
        up.weights[j] += 1e-6, down.weights[j] -= 1e-6;
        const double fd =
            (optv_nll(g, f, up, trips, nullptr, 1) - optv_nll(g, f, down, trips, nullptr, 1)) /
            2e-6;
        EXPECT_NEAR(gradient[j], fd, 1e-5 * std::max(1.0, std::abs(fd))) << j;
    }
    // the route: the path maximising the product of u, by enumeration
    const auto& trip = trips.front().edges;
    const auto route = optv_route(g, f, truth, trip.front(), trip.back());
    ASSERT_TRUE(route);
    double best = INFINITY;
    for (const auto& z : simple_paths(g, trip.front(), trip.back())) {
        double c = 0;
        for (std::size_t i = 1; i < z.size(); ++i) {
            const auto p = optv_policy(g, f, truth, z[i - 1], trip.back());
            std::size_t j = 0;
            while (g.transition_targets()[g.first_out()[z[i - 1].value()] + j] != z[i].value()) ++j;
            c -= std::log(p[j]);
        }
        best = std::min(best, c);
    }
    EXPECT_NEAR(route->cost, best, 1e-9);
    // maximum likelihood: w on the scaled counts, so w / scale against the truth
    const auto r = optv(g, f, trips, {});
    const Eigen::VectorXd learned = r.model.weights.cwiseQuotient(r.model.scale);
    for (int j = 0; j < 2; ++j)
        EXPECT_NEAR(learned[j], truth.weights[j], 0.1 * truth.weights[j]) << j;
}

TEST(Birl, PosteriorConcentratesAroundTheTruthAsTripsGrow) {
    const auto g = testing::grid_graph(4, 4, 6);
    const auto f =
        maxent::model_features(g, {"travel_time", "turn_left"}, maxent::convergent_move_cost(g));
    const Eigen::Vector2d truth(0.15, 1.2);
    maxent::SampleOptions so;
    so.trips = 1600;
    so.seed = 9;
    const auto all = maxent::sample_trips(g, f, truth, so);
    BirlOptions o;
    o.samples = 1500;
    o.burn_in = 200;
    const std::vector<maxent::Trip> few(all.begin(), all.begin() + 100);
    const maxent::Likelihood small(g, f, few), large(g, f, all);
    const auto a = bayesian_irl(small, f, o), b = bayesian_irl(large, f, o);
    for (int j = 0; j < 2; ++j) {
        // 16 times the trips: about a quarter of the spread (at least a third here)
        EXPECT_LT(b.sd[j], a.sd[j] / 3) << j;
        EXPECT_NEAR(b.mean[j], truth[j], 4 * b.sd[j]) << j;
        EXPECT_LE(b.lower[j], truth[j]);
        EXPECT_GE(b.upper[j], truth[j]);
    }
    EXPECT_GT(b.acceptance, 0.1);
    EXPECT_LT(b.acceptance, 0.7);
}

}  // namespace
}  // namespace routepref::baselines
