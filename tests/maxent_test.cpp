#include <gtest/gtest.h>

#include <Eigen/LU>
#include <atomic>
#include <cmath>
#include <functional>
#include <map>
#include <numeric>
#include <optional>
#include <random>
#include <thread>

#include "graph/shortest_path.hpp"
#include "maxent/information.hpp"
#include "maxent/likelihood.hpp"
#include "maxent/trainer.hpp"
#include "tests/test_graphs.hpp"
#include "tests/thread_team.hpp"

namespace routepref::maxent {
namespace {

const std::vector<std::string> kFeatures = {"travel_time",       "length",       "traffic_light",
                                            "class_residential", "turn_left",    "turn_right",
                                            "turn_uturn",        "turn_straight"};

// Brute force: enumerate every path from o that ends at the first visit of d, pruning a
// branch once its weight drops below 1e-22 of the cheapest path's (the pruned tail is then
// far below the 1e-8 tolerance). Returns log Z and the expected feature counts.
struct Enumerated {
    double log_z;
    Eigen::VectorXd expected;
    std::size_t paths = 0;
    Eigen::MatrixXd covariance;  // of the path features
};

Enumerated enumerate(const graph::RoadGraph& g, const graph::FeatureMatrices& f,
                     const Eigen::VectorXd& theta, std::uint32_t o, std::uint32_t d,
                     double shortest) {
    Eigen::VectorXd ec, tc;
    graph::costs(f, theta, ec, tc);
    const double cutoff = shortest + std::log(1e22);
    double z = 0;
    Eigen::VectorXd weighted = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(f.size()));
    Eigen::VectorXd counts = weighted;
    Eigen::MatrixXd second = Eigen::MatrixXd::Zero(counts.size(), counts.size());
    std::size_t paths = 0;
    std::function<void(std::uint32_t, double)> dfs = [&](std::uint32_t e, double cost) {
        if (cost > cutoff) return;
        if (e == d) {
            // weights relative to the cheapest path, to stay in range
            const double w = std::exp(-(cost - shortest));
            z += w;
            weighted += w * counts;
            second += w * counts * counts.transpose();
            ++paths;
            return;
        }
        for (auto t = g.first_out()[e]; t < g.first_out()[e + 1]; ++t) {
            const auto a = g.transition_targets()[t];
            Eigen::VectorXd add = Eigen::VectorXd::Zero(counts.size());
            for (std::size_t c = 0; c < f.edge_columns.size(); ++c)
                add[f.edge_columns[c]] = f.edge(a, c);
            for (std::size_t c = 0; c < f.transition_columns.size(); ++c)
                add[f.transition_columns[c]] = f.transition(t, c);
            counts += add;
            dfs(a, cost + tc[t] + ec[a]);
            counts -= add;
        }
    };
    dfs(o, 0);
    const Eigen::VectorXd mean = weighted / z;
    return {std::log(z) - shortest, mean, paths, second / z - mean * mean.transpose()};
}

struct Case {
    graph::RoadGraph graph;
    graph::FeatureMatrices features;
    std::vector<Trip> trips;
    Eigen::VectorXd theta;
};

// `count` random walks on g from random edges, each of `steps` moves plus up to `more` - 1
// more (drawn per walk where `more` > 0), cut at the first visit of its last edge; walks left
// with one edge are dropped.
std::vector<Trip> random_walks(const graph::RoadGraph& g, std::mt19937& rng, int count, int steps,
                               int more = 0) {
    std::vector<Trip> trips;
    for (int i = 0; i < count; ++i) {
        std::uint32_t e = rng() % g.num_edges();
        Trip t{{graph::EdgeIndex(e)}};
        const int n =
            steps + (more > 0 ? static_cast<int>(rng() % static_cast<unsigned>(more)) : 0);
        for (int s = 0; s < n; ++s) {
            const auto b = g.first_out()[e], end = g.first_out()[e + 1];
            e = g.transition_targets()[b + rng() % (end - b)];
            t.edges.push_back(graph::EdgeIndex(e));
        }
        t.edges.erase(std::find(t.edges.begin(), t.edges.end(), t.edges.back()) + 1, t.edges.end());
        if (t.edges.size() > 1) trips.push_back(t);
    }
    return trips;
}

Case make_case(unsigned seed) {
    Case c{testing::grid_graph(2, 3, seed), {}, {}, {}};
    c.features = graph::compute_features(c.graph, kFeatures);
    c.theta.resize(static_cast<Eigen::Index>(kFeatures.size()));
    // every move costs >= 2.5 + ~0.3: cycles (U-turns included) are expensive enough for the
    // enumeration to converge fast, but cheap enough to carry real mass
    c.theta << 0.25, 0.004, 0.6, 0.4, 1.0, 0.7, 1.5, 0.3;
    std::mt19937 rng(seed);
    c.trips = random_walks(c.graph, rng, 12, 6);
    return c;
}

// The features of a trip counted here, not by path_features: every move charges its
// transition's features and those of the edge it enters.
Eigen::VectorXd counted_features(const graph::RoadGraph& g, const graph::FeatureMatrices& f,
                                 const std::vector<graph::EdgeIndex>& edges) {
    Eigen::VectorXd counts = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(f.size()));
    for (std::size_t i = 1; i < edges.size(); ++i) {
        std::size_t t = g.first_out()[edges[i - 1].value()];
        while (g.transition_targets()[t] != edges[i].value()) ++t;
        for (std::size_t c = 0; c < f.edge_columns.size(); ++c)
            counts[f.edge_columns[c]] += f.edge(edges[i].value(), c);
        for (std::size_t c = 0; c < f.transition_columns.size(); ++c)
            counts[f.transition_columns[c]] += f.transition(t, c);
    }
    return counts;
}

TEST(Likelihood, EqualsBruteForceEnumeration) {
    // without and with a move cost (charged on every move of every path, the trips' too)
    for (const auto& [seed, kappa] : {std::pair{1u, 0.0}, {2u, 0.0}, {3u, 0.0}, {1u, 0.7}}) {
        Case c = make_case(seed);
        c.features.move_cost = kappa;
        ASSERT_GE(c.trips.size(), 5u);
        Likelihood lik(c.graph, c.features, c.trips);
        const Evaluation ev = lik.evaluate(c.theta, 1);
        ASSERT_FALSE(ev.diverged);

        double nll = 0;
        Eigen::VectorXd grad = Eigen::VectorXd::Zero(c.theta.size());
        Eigen::VectorXd ec, tc;
        graph::costs(c.features, c.theta, ec, tc);
        for (const auto& trip : c.trips) {
            const auto best =
                graph::shortest_path(c.graph, ec, tc, trip.edges.front(), trip.edges.back());
            ASSERT_TRUE(best);
            const Enumerated en =
                enumerate(c.graph, c.features, c.theta, trip.edges.front().value(),
                          trip.edges.back().value(), best->cost);
            const Eigen::VectorXd obs = counted_features(c.graph, c.features, trip.edges);
            nll += c.theta.dot(obs) + kappa * static_cast<double>(trip.edges.size() - 1) + en.log_z;
            grad += obs - en.expected;
            EXPECT_GT(en.paths, 1000u);  // cycles: far more paths than simple ones
        }
        EXPECT_NEAR(ev.nll, nll, 1e-9 * std::abs(nll));
        for (Eigen::Index j = 0; j < grad.size(); ++j)
            EXPECT_NEAR(ev.gradient[j], grad[j], 1e-9 * std::max(1.0, grad.cwiseAbs().maxCoeff()))
                << kFeatures[j];
    }
}

TEST(Likelihood, GradientEqualsFiniteDifferences) {
    Case c = make_case(4);
    Likelihood lik(c.graph, c.features, c.trips);
    const Evaluation ev = lik.evaluate(c.theta, 1);
    for (Eigen::Index j = 0; j < c.theta.size(); ++j) {
        const double h = 1e-5 * std::max(1.0, std::abs(c.theta[j]));
        Eigen::VectorXd up = c.theta, down = c.theta;
        up[j] += h;
        down[j] -= h;
        const double fd = (lik.evaluate(up, 1).nll - lik.evaluate(down, 1).nll) / (2 * h);
        EXPECT_NEAR(ev.gradient[j], fd, 1e-6 * std::max(1.0, std::abs(fd))) << kFeatures[j];
    }
}

TEST(Information, EqualsTheEnumeratedCovarianceOfThePathFeatures) {
    // the Hessian of the summed NLL is the summed covariance of the path features
    Case c = make_case(5);
    Likelihood lik(c.graph, c.features, c.trips);
    Eigen::VectorXd ec, tc;
    graph::costs(c.features, c.theta, ec, tc);
    Eigen::MatrixXd want = Eigen::MatrixXd::Zero(c.theta.size(), c.theta.size());
    for (const auto& trip : c.trips) {
        const auto best =
            graph::shortest_path(c.graph, ec, tc, trip.edges.front(), trip.edges.back());
        ASSERT_TRUE(best);
        want += enumerate(c.graph, c.features, c.theta, trip.edges.front().value(),
                          trip.edges.back().value(), best->cost)
                    .covariance;
    }
    const Eigen::MatrixXd h = observed_information(lik, c.theta, 1);
    const double scale = want.cwiseAbs().maxCoeff();
    for (Eigen::Index i = 0; i < h.rows(); ++i)
        for (Eigen::Index j = 0; j < h.cols(); ++j)
            EXPECT_NEAR(h(i, j), want(i, j), 1e-5 * scale) << kFeatures[i] << " " << kFeatures[j];
    // standard errors from its inverse
    const Eigen::VectorXd se = standard_errors(h);
    const Eigen::MatrixXd inverse = want.inverse();
    for (Eigen::Index j = 0; j < se.size(); ++j)
        EXPECT_NEAR(se[j], std::sqrt(inverse(j, j)), 1e-3 * std::sqrt(inverse(j, j)));
}

TEST(Information, StandardErrorsLeaveOutWhatTheTripsDoNotIdentify) {
    // by hand: the inverse of [[4, 1], [1, 2]] is [[2, -1], [-1, 4]] / 7; the third weight
    // has no information at all
    Eigen::MatrixXd h(3, 3);
    h << 4, 1, 0, 1, 2, 0, 0, 0, 0;
    const Eigen::VectorXd se = standard_errors(h);
    EXPECT_NEAR(se[0], std::sqrt(2.0 / 7), 1e-15);
    EXPECT_NEAR(se[1], std::sqrt(4.0 / 7), 1e-15);
    EXPECT_TRUE(std::isnan(se[2]));
    // the penalty 2 l2 I joins the identified block only: [[5, 1], [1, 3]]^-1 = [[3, -1],
    // [-1, 5]] / 14
    const Eigen::VectorXd penalised = standard_errors(h, 0.5);
    EXPECT_NEAR(penalised[0], std::sqrt(3.0 / 14), 1e-15);
    EXPECT_NEAR(penalised[1], std::sqrt(5.0 / 14), 1e-15);
    EXPECT_TRUE(std::isnan(penalised[2]));
    // an identified block that is not positive definite: none
    h(0, 1) = h(1, 0) = 3;
    EXPECT_TRUE(standard_errors(h).array().isNaN().all());
}

TEST(Likelihood, SameBitsForAnyThreadCount) {
    const graph::RoadGraph g = testing::grid_graph(6, 6, 9);
    const auto f = graph::compute_features(g, kFeatures);
    Case c = make_case(5);  // for its weights, on a bigger grid
    std::mt19937 rng(5);
    const std::vector<Trip> trips = random_walks(g, rng, 60, 10);
    Likelihood lik(g, f, trips);
    const Evaluation one = lik.evaluate(c.theta, 1), two = lik.evaluate(c.theta, 2),
                     three = lik.evaluate(c.theta, 3);
    EXPECT_GT(lik.num_destinations(), 8u);  // more than one block of destinations
    EXPECT_EQ(one.nll, two.nll);
    EXPECT_EQ(one.nll, three.nll);
    for (Eigen::Index j = 0; j < one.gradient.size(); ++j) {
        EXPECT_EQ(one.gradient[j], two.gradient[j]);
        EXPECT_EQ(one.gradient[j], three.gradient[j]);
    }
}

// Trip sets on the same active edges (any two on a strongly connected grid) share one factor
// pattern, made once; a set on other edges (none: no trips) gets its own. Each evaluates to the
// bits of its likelihood made alone.
TEST(Likelihood, SeveralShareThePatternOfTheSameActiveEdges) {
    const graph::RoadGraph g = testing::grid_graph(6, 6, 9);
    const auto f = graph::compute_features(g, kFeatures);
    const Eigen::VectorXd theta = make_case(5).theta;
    std::mt19937 rng(7);
    const std::vector<Trip> train = random_walks(g, rng, 40, 10),
                            validation = random_walks(g, rng, 9, 6), none;
    const std::vector<const std::vector<Trip>*> sets{&train, &validation, &none};
    const std::vector<std::vector<TripSummary>> summaries{
        summarise(g, f, train), summarise(g, f, validation), summarise(g, f, none)};
    const std::vector<const std::vector<TripSummary>*> summary_sets{&summaries[0], &summaries[1],
                                                                    &summaries[2]};
    const auto liks = Likelihood::several(g, f, summary_sets);
    ASSERT_EQ(liks.size(), 3u);
    EXPECT_EQ(&liks[0].factor_pattern(), &liks[1].factor_pattern());
    EXPECT_NE(&liks[0].factor_pattern(), &liks[2].factor_pattern());
    for (std::size_t i = 0; i < 2; ++i) {
        const Likelihood alone(g, f, *sets[i]);
        const auto a = alone.evaluate(theta, 1), b = liks[i].evaluate(theta, 1);
        EXPECT_GT(b.trips, 0u);
        EXPECT_EQ(a.nll, b.nll) << i;
        for (Eigen::Index j = 0; j < a.gradient.size(); ++j)
            EXPECT_EQ(a.gradient[j], b.gradient[j]);
    }
}

// A distributed evaluation's processes each solve their lanes and whichever blocks they take
// from the shared queue first (mpi/distributed.hpp): two such shares, with the blocks in a
// shuffled order split between them (one with the lanes and their reverse pass, on 2
// threads), sum to the bits of one evaluation.
TEST(Likelihood, BlocksTakenInAnyOrderBySeveralCallsSumToTheSameBits) {
    const graph::RoadGraph g = testing::grid_graph(6, 6, 9);
    const auto f = graph::compute_features(g, kFeatures);
    std::mt19937 rng(8);
    const std::vector<Trip> trips = random_walks(g, rng, 80, 2, 12);
    Likelihood lik(g, f, trips);
    // dear moves (about 100 each): the long trips cost more than the joint solves allow
    // (likelihood.cpp) and are solved in their blocks, the short ones jointly in the lanes
    Eigen::VectorXd theta(static_cast<Eigen::Index>(kFeatures.size()));
    theta << 10, 0.16, 24, 16, 40, 28, 60, 12;
    const Evaluation whole = lik.evaluate(theta, 1);
    ASSERT_FALSE(whole.diverged);
    std::vector<std::size_t> order(lik.num_blocks());
    std::iota(order.begin(), order.end(), 0);
    std::shuffle(order.begin(), order.end(), rng);
    const std::size_t cut = order.size() / 2;
    auto taking = [&](std::size_t from, std::size_t to) {
        return [&order, at = from, to]() mutable -> std::optional<std::size_t> {
            if (at == to) return std::nullopt;
            return order[at++];
        };
    };
    const std::size_t lanes[] = {0, 1}, lane1[] = {1};
    auto first = lik.block_terms(theta, taking(0, cut), lanes, 2);
    auto second = lik.block_terms(theta, taking(cut, order.size()), {}, 1);
    // the lanes' reverse pass needs all their seeds: one lane alone is refused
    EXPECT_THROW(lik.block_terms(theta, taking(0, 0), lane1, 1), std::invalid_argument);
    ASSERT_EQ(first.joint_expected.size(), theta.size());
    EXPECT_GT(first.joint_expected.norm(), 0);
    EXPECT_EQ(second.joint_expected.size(), 0);
    // both kinds of work carry terms: blocks in both shares, and the lanes
    auto carrying = [](const auto& units) {
        return std::count_if(units.begin(), units.end(),
                             [](const auto& u) { return u.second.gradient.norm() > 0; });
    };
    EXPECT_GE(carrying(first.blocks), 2);
    EXPECT_GE(carrying(second.blocks), 2);
    EXPECT_EQ(carrying(first.lanes), 2);
    EXPECT_TRUE(second.lanes.empty());
    EXPECT_EQ(first.blocks.size(), cut);
    for (auto& b : second.blocks) first.blocks.push_back(std::move(b));
    const Evaluation shared = lik.sum_blocks(first);
    EXPECT_EQ(shared.nll, whole.nll);
    for (Eigen::Index j = 0; j < whole.gradient.size(); ++j)
        EXPECT_EQ(shared.gradient[j], whole.gradient[j]) << j;
    // a block nobody took is missing from the sum, never silently left out
    first.blocks.pop_back();
    EXPECT_THROW(lik.sum_blocks(first), std::invalid_argument);
}

// A team's processes (threads standing in for them, as mpi::DistributedEvaluator runs them):
// each factorises in shares, solves the lanes l mod the team's size and whichever blocks it
// takes from one counter, and runs its share of the lanes' reverse pass with every lane's
// seeds where it reads them (one process of 3 solves no lane). Their terms sum to the bits of
// one evaluation, and every process's lanes' expected counts are the same. With all trips to
// one destination, the one joint destination leaves lane 1 without members.
TEST(Likelihood, TeamsSumTheirSharesToTheOneProcessBits) {
    const graph::RoadGraph g = testing::grid_graph(6, 6, 9);
    const auto f = graph::compute_features(g, kFeatures);
    Eigen::VectorXd theta(static_cast<Eigen::Index>(kFeatures.size()));
    theta << 10, 0.16, 24, 16, 40, 28, 60, 12;  // joint and block destinations, as above
    std::mt19937 rng(8);
    const std::vector<Trip> many = random_walks(g, rng, 80, 2, 12);
    std::vector<Trip> to_one;
    {
        const auto walks = random_walks(g, rng, 400, 2);
        std::map<std::uint32_t, int> ends;
        for (const auto& t : walks) ++ends[t.edges.back().value()];
        const auto most = std::max_element(ends.begin(), ends.end(), [](auto a, auto b) {
                              return a.second < b.second;
                          })->first;
        for (const auto& t : walks)
            if (t.edges.back().value() == most) to_one.push_back(t);
        ASSERT_GE(to_one.size(), 3u);
    }
    const std::vector<Trip>* cases[] = {&many, &to_one};
    for (const auto* trips : cases) {
        const Likelihood lik(g, f, *trips);
        const Evaluation whole = lik.evaluate(theta, 1);
        ASSERT_FALSE(whole.diverged);
        for (const int processes : {2, 3}) {
            const ThreadTeam team(processes);
            std::atomic<std::size_t> taken{0};
            std::vector<Likelihood::Partial> parts(static_cast<std::size_t>(processes));
            std::vector<std::thread> run;
            for (int r = 0; r < processes; ++r)
                run.emplace_back([&, r] {
                    std::vector<std::size_t> lanes;
                    for (auto l = static_cast<std::size_t>(r); l < Likelihood::kLanes;
                         l += static_cast<std::size_t>(processes))
                        lanes.push_back(l);
                    const Likelihood::NextBlock next = [&]() -> std::optional<std::size_t> {
                        const auto b = taken++;
                        if (b >= lik.num_blocks()) return std::nullopt;
                        return b;
                    };
                    parts[static_cast<std::size_t>(r)] =
                        lik.block_terms(theta, next, lanes, 1, &team.member(r));
                });
            for (auto& t : run) t.join();
            Likelihood::Partial all;
            all.factor_nonzeros = parts[0].factor_nonzeros;
            all.joint_expected = parts[0].joint_expected;
            ASSERT_EQ(all.joint_expected.size(), theta.size());
            EXPECT_GT(all.joint_expected.norm(), 0);
            for (auto& part : parts) {
                EXPECT_TRUE(part.joint_expected == all.joint_expected) << processes;
                for (auto& b : part.blocks) all.blocks.push_back(std::move(b));
                for (auto& l : part.lanes) all.lanes.push_back(std::move(l));
            }
            const Evaluation shared = lik.sum_blocks(all);
            EXPECT_EQ(shared.nll, whole.nll) << processes << " processes";
            for (Eigen::Index j = 0; j < whole.gradient.size(); ++j)
                EXPECT_EQ(shared.gradient[j], whole.gradient[j])
                    << processes << " processes, " << j;
        }
    }
}

TEST(Likelihood, DetectsDivergence) {
    Case c = make_case(6);
    Likelihood lik(c.graph, c.features, c.trips);
    // almost free cycles: Z is infinite, which must be reported, not returned as a number
    Eigen::VectorXd cheap = Eigen::VectorXd::Constant(c.theta.size(), 1e-4);
    const Evaluation ev = lik.evaluate(cheap, 1);
    EXPECT_TRUE(ev.diverged);
    EXPECT_TRUE(std::isinf(ev.nll));
}

TEST(Likelihood, RejectsInvalidTrips) {
    Case c = make_case(7);
    // two edges that are not connected by a transition
    std::uint32_t a = 0, b = 0;
    for (; b < c.graph.num_edges(); ++b)
        if (!c.graph.find_transition(graph::EdgeIndex(a), graph::EdgeIndex(b)) && b != a) break;
    EXPECT_THROW(
        Likelihood(c.graph, c.features, {Trip{{graph::EdgeIndex(a), graph::EdgeIndex(b)}}}),
        std::invalid_argument);
}

// With L2, the trained weights are where the regularised loss NLL(theta) + l2 |theta|^2 is
// stationary: its central differences, computed from evaluations alone, vanish at every
// weight above its bound (and point up at a weight on the bound).
TEST(Trainer, L2OptimumIsStationaryByFiniteDifferences) {
    Case c = make_case(4);
    Likelihood lik(c.graph, c.features, c.trips);
    TrainOptions to;
    to.l2 = 2.0;
    to.relative_decrease = 0;  // to the gradient test alone, and a tight one
    to.epsilon = 1e-9;
    to.max_iterations = 1000;
    const TrainResult r = train(lik, to);
    ASSERT_EQ(r.status, TrainStatus::converged) << r.message;
    auto loss = [&](const Eigen::VectorXd& th) {
        return lik.evaluate(th, 1).nll + to.l2 * th.squaredNorm();
    };
    // the step shrinks with the feature's size: length is in metres, its curvature large
    Eigen::VectorXd largest = Eigen::VectorXd::Ones(r.theta.size());
    for (std::size_t k = 0; k < c.features.edge_columns.size(); ++k)
        largest[c.features.edge_columns[k]] =
            std::max(1.0, c.features.edge.col(static_cast<Eigen::Index>(k)).cwiseAbs().maxCoeff());
    for (Eigen::Index j = 0; j < r.theta.size(); ++j) {
        const double h = 1e-5 / largest[j];
        Eigen::VectorXd up = r.theta, down = r.theta;
        up[j] += h, down[j] = std::max(0.0, down[j] - h);
        const double slope = (loss(up) - loss(down)) / (up[j] - down[j]);
        if (r.theta[j] > 1e-6)
            EXPECT_NEAR(slope, 0.0, 1e-3) << kFeatures[j];  // half the L2 term: l2 theta_j >= 0.02
        else
            EXPECT_GT(slope, -1e-3) << kFeatures[j];
    }
}

// A λ grid ranks its λs on runs to a loose tolerance and fits the chosen one on: what it
// returns must be as stationary as a run to the full tolerance (central differences of the
// evaluations alone), and the chosen λ the one with the least validation NLL.
TEST(Trainer, LambdaGridFitsTheChosenLambdaToTheFullTolerance) {
    Case c = make_case(4);
    Likelihood lik(c.graph, c.features, c.trips);
    Case v = make_case(4);  // the same graph: its trips again, as the validation set
    Likelihood validation(c.graph, c.features, v.trips);
    TrainOptions to;
    to.relative_decrease = 0;
    to.epsilon = 1e-7;
    to.max_iterations = 1000;
    to.ranking_decrease = 1e-3;  // loose enough that the ranking runs stop far from it
    const auto sel = select_l2(lik, validation, {16.0, 2.0}, to);
    ASSERT_EQ(sel.result.status, TrainStatus::converged) << sel.result.message;
    auto at_least = std::min_element(sel.grid.begin(), sel.grid.end(),
                                     [](auto a, auto b) { return a.second < b.second; });
    EXPECT_EQ(sel.l2, at_least->first);
    auto loss = [&](const Eigen::VectorXd& th) {
        return lik.evaluate(th, 1).nll + sel.l2 * th.squaredNorm();
    };
    Eigen::VectorXd largest = Eigen::VectorXd::Ones(sel.result.theta.size());
    for (std::size_t k = 0; k < c.features.edge_columns.size(); ++k)
        largest[c.features.edge_columns[k]] =
            std::max(1.0, c.features.edge.col(static_cast<Eigen::Index>(k)).cwiseAbs().maxCoeff());
    for (Eigen::Index j = 0; j < sel.result.theta.size(); ++j) {
        const double h = 1e-5 / largest[j];
        Eigen::VectorXd up = sel.result.theta, down = sel.result.theta;
        up[j] += h, down[j] = std::max(0.0, down[j] - h);
        const double slope = (loss(up) - loss(down)) / (up[j] - down[j]);
        if (sel.result.theta[j] > 1e-6)
            EXPECT_NEAR(slope, 0.0, 1e-3) << kFeatures[j];
        else
            EXPECT_GT(slope, -1e-3) << kFeatures[j];
    }
}

}  // namespace
}  // namespace routepref::maxent
