#include "baselines/optv.hpp"

#include <LBFGS.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <ostream>

#include "baselines/planning.hpp"
#include "graph/edge_search.hpp"

namespace routepref::baselines {

using graph::EdgeIndex;
using graph::EdgeSearch;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The fastest-route feature counts phi_d to destination d (backward search under travel time).
struct ValueFeatures {
    const graph::RoadGraph& graph;
    const graph::FeatureMatrices& features;
    Eigen::VectorXd time, no_turn_cost;
    DestinationValues values;
    ValueFeatures(const graph::RoadGraph& g, const graph::FeatureMatrices& f)
        : graph(g),
          features(f),
          time(static_cast<Eigen::Index>(g.num_edges())),
          no_turn_cost(Eigen::VectorXd::Zero(static_cast<Eigen::Index>(g.num_transitions()))),
          values(g) {
        for (std::size_t e = 0; e < g.num_edges(); ++e)
            time[static_cast<Eigen::Index>(e)] = g.travel_time_s(EdgeIndex(e));
    }
    void solve(EdgeIndex d, std::vector<std::uint32_t> needed) {
        values.solve(features, time, no_turn_cost, d, std::move(needed), true);
    }
};

// log-sum-exp of -w.phi over the ways on from e that reach d, with the probabilities.
struct Choice {
    std::vector<double> p;  // per transition out of e (0 where d is unreachable)
    double log_sum = -kInf;
};
Choice choice(const graph::RoadGraph& g, const ValueFeatures& vf, const OptvModel& m,
              std::uint32_t e) {
    Choice c;
    const auto first_out = g.first_out();
    const auto targets = g.transition_targets();
    std::vector<double> v;
    double lowest = kInf;
    for (auto t = first_out[e]; t < first_out[e + 1]; ++t) {
        const auto a = targets[t];
        v.push_back(vf.values.settled(a) ? m.weights.dot(vf.values.counts(a).cwiseQuotient(m.scale))
                                         : kInf);
        lowest = std::min(lowest, v.back());
    }
    if (lowest == kInf) return c;
    double sum = 0;
    for (double x : v) sum += x < kInf ? std::exp(lowest - x) : 0.0;
    for (double x : v) c.p.push_back(x < kInf ? std::exp(lowest - x) / sum : 0.0);
    c.log_sum = -lowest + std::log(sum);
    return c;
}

}  // namespace

double optv_nll(const graph::RoadGraph& g, const graph::FeatureMatrices& f, const OptvModel& m,
                const std::vector<maxent::Trip>& trips, Eigen::VectorXd* gradient, int threads) {
    const auto groups = group_by_destination(trips);
    const auto k = m.weights.size();
    std::vector<double> nll(groups.size(), 0);
    std::vector<Eigen::VectorXd> grad(groups.size(), Eigen::VectorXd::Zero(k));
    const auto first_out = g.first_out();
    const auto targets = g.transition_targets();
    const int n = threads > 0 ? threads : omp_get_max_threads();
#pragma omp parallel num_threads(n)
    {
        ValueFeatures vf(g, f);
#pragma omp for schedule(dynamic)
        for (std::size_t q = 0; q < groups.size(); ++q) {
            const auto& [d, members] = groups[q];
            const auto needed = choice_targets(g, trips, members);
            vf.solve(EdgeIndex(d), needed);
            for (auto i : members)
                for (std::size_t s = 0; s + 1 < trips[i].edges.size(); ++s) {
                    const auto e = trips[i].edges[s].value();
                    const auto taken = trips[i].edges[s + 1].value();
                    const auto c = choice(g, vf, m, e);
                    const Eigen::VectorXd phi = vf.values.counts(taken).cwiseQuotient(m.scale);
                    nll[q] += m.weights.dot(phi) + c.log_sum;
                    if (!gradient) continue;
                    grad[q] += phi;
                    std::size_t j = 0;
                    for (auto t = first_out[e]; t < first_out[e + 1]; ++t, ++j)
                        if (c.p[j] > 0)
                            grad[q] -= c.p[j] * vf.values.counts(targets[t]).cwiseQuotient(m.scale);
                }
        }
    }
    double total = 0;
    Eigen::VectorXd g_total = Eigen::VectorXd::Zero(k);
    for (std::size_t q = 0; q < groups.size(); ++q) total += nll[q], g_total += grad[q];
    if (gradient) *gradient = g_total;
    return total;
}

std::vector<double> optv_policy(const graph::RoadGraph& g, const graph::FeatureMatrices& f,
                                const OptvModel& m, EdgeIndex e, EdgeIndex d) {
    ValueFeatures vf(g, f);
    std::vector<std::uint32_t> needed;
    for (auto t = g.first_out()[e.value()]; t < g.first_out()[e.value() + 1]; ++t)
        needed.push_back(g.transition_targets()[t]);
    vf.solve(d, needed);
    auto c = choice(g, vf, m, e.value());
    if (c.p.empty()) c.p.assign(needed.size(), 0.0);
    return c.p;
}

std::optional<graph::Path> optv_route(const graph::RoadGraph& g, const graph::FeatureMatrices& f,
                                      const OptvModel& m, EdgeIndex from, EdgeIndex to) {
    ValueFeatures vf(g, f);
    vf.solve(to, {});
    // -log u(a | e, d) per transition, each edge's choice made when the search first needs it
    std::vector<double> cost(g.num_transitions(), kInf);
    std::vector<bool> done(g.num_edges(), false);
    const auto first_out = g.first_out();
    const auto sources = g.transition_sources();
    const auto move_cost = [&](std::uint32_t t, std::uint32_t) {
        const auto e = sources[t];
        if (!done[e]) {
            done[e] = true;
            const auto c = choice(g, vf, m, e);
            for (std::size_t j = 0; j < c.p.size(); ++j)
                cost[first_out[e] + j] = c.p[j] > 0 ? -std::log(c.p[j]) : kInf;
        }
        return cost[t];
    };
    EdgeSearch search(g);
    search.start_at(from);
    search.run(
        move_cost, [](std::uint32_t) { return 0.0; },
        [&](EdgeIndex e, double) {
            return e == to ? EdgeSearch::Next::stop : EdgeSearch::Next::expand;
        });
    if (!(search.distance(to) < kInf)) return std::nullopt;
    graph::Path p;
    p.cost = search.distance(to);
    for (auto e = to; e.valid(); e = search.parent(e)) p.edges.push_back(e);
    std::reverse(p.edges.begin(), p.edges.end());
    return p;
}

OptvResult optv(const graph::RoadGraph& g, const graph::FeatureMatrices& f,
                const std::vector<maxent::Trip>& trips, const OptvOptions& o) {
    const auto k = static_cast<Eigen::Index>(f.size());
    OptvResult r;
    r.model.scale = feature_scale(expert_features(g, f, trips));
    const double n = static_cast<double>(std::max<std::size_t>(trips.size(), 1));
    const auto objective = [&](const Eigen::VectorXd& w, Eigen::VectorXd& grad) {
        OptvModel m{w, r.model.scale};
        const double value = optv_nll(g, f, m, trips, &grad, o.threads) / n;
        grad /= n;
        return value;
    };
    LBFGSpp::LBFGSParam<double> param;
    param.epsilon = 1e-6;
    param.max_iterations = o.max_iterations;
    LBFGSpp::LBFGSSolver<double> solver(param);
    Eigen::VectorXd w = Eigen::VectorXd::Ones(k);
    double fx = 0;
    try {
        r.iterations = solver.minimize(objective, w, fx);
        r.status = r.iterations < o.max_iterations ? "converged" : "iteration_limit";
    } catch (const std::exception&) {
        r.status = "line_search_failed";
    }
    r.model.weights = w;
    Eigen::VectorXd grad;
    r.nll_per_trip = objective(w, grad);
    if (o.progress)
        *o.progress << "optv: NLL per trip " << std::setprecision(5) << r.nll_per_trip << " ("
                    << r.status << ")\n";
    return r;
}

}  // namespace routepref::baselines
