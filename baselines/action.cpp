#include "baselines/action.hpp"

#include <LBFGSB.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <ostream>

#include "baselines/planning.hpp"

namespace routepref::baselines {

using graph::EdgeIndex;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Features of the move along transition t onto edge a.
Eigen::VectorXd one_move_features(const graph::FeatureMatrices& f, std::uint32_t t,
                                  std::uint32_t a) {
    Eigen::VectorXd c = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(f.size()));
    for (std::size_t j = 0; j < f.edge_columns.size(); ++j)
        c[f.edge_columns[j]] += f.edge(a, static_cast<Eigen::Index>(j));
    for (std::size_t j = 0; j < f.transition_columns.size(); ++j)
        c[f.transition_columns[j]] += f.transition(t, static_cast<Eigen::Index>(j));
    return c;
}

}  // namespace

double action_nll(const graph::RoadGraph& g, const graph::FeatureMatrices& f,
                  const Eigen::VectorXd& theta, const std::vector<maxent::Trip>& trips,
                  Eigen::VectorXd* gradient, int threads) {
    Eigen::VectorXd edge_cost, transition_cost;
    graph::costs(f, theta, edge_cost, transition_cost);
    const auto groups = group_by_destination(trips);
    const auto k = static_cast<Eigen::Index>(f.size());
    std::vector<double> nll(groups.size(), 0);
    std::vector<Eigen::VectorXd> grad(groups.size(), Eigen::VectorXd::Zero(k));
    const auto first_out = g.first_out();
    const auto targets = g.transition_targets();
    const int n = threads > 0 ? threads : omp_get_max_threads();
#pragma omp parallel num_threads(n)
    {
        DestinationValues v(g);
#pragma omp for schedule(dynamic)
        for (std::size_t q = 0; q < groups.size(); ++q) {
            const auto& [d, members] = groups[q];
            const auto needed = choice_targets(g, trips, members);
            // an edge that cannot reach d is never settled: the search then runs to the end
            v.solve(f, edge_cost, transition_cost, EdgeIndex(d), needed, gradient != nullptr);
            std::vector<double> qv;
            for (auto i : members)
                for (std::size_t s = 0; s + 1 < trips[i].edges.size(); ++s) {
                    const auto e = trips[i].edges[s].value();
                    const auto taken = trips[i].edges[s + 1].value();
                    // Q of each way on, and the log-sum-exp over the reachable ones
                    qv.clear();
                    double lowest = kInf, q_taken = kInf;
                    for (auto t = first_out[e]; t < first_out[e + 1]; ++t) {
                        const auto a = targets[t];
                        const double qa =
                            v.settled(a) ? transition_cost[t] + edge_cost[a] + v.value(a) : kInf;
                        qv.push_back(qa);
                        lowest = std::min(lowest, qa);
                        if (a == taken) q_taken = std::min(q_taken, qa);
                    }
                    double sum = 0;
                    for (double qa : qv)
                        if (qa < kInf) sum += std::exp(lowest - qa);
                    nll[q] += q_taken - lowest + std::log(sum);
                    if (!gradient) continue;
                    auto& gq = grad[q];
                    std::size_t j = 0;
                    for (auto t = first_out[e]; t < first_out[e + 1]; ++t, ++j) {
                        if (!(qv[j] < kInf)) continue;
                        const auto a = targets[t];
                        const double p = std::exp(lowest - qv[j]) / sum;
                        const Eigen::VectorXd dq = one_move_features(f, t, a) + v.counts(a);
                        gq -= p * dq;
                        if (a == taken) gq += dq;
                    }
                }
        }
    }
    double total = 0;
    Eigen::VectorXd g_total = Eigen::VectorXd::Zero(k);
    for (std::size_t q = 0; q < groups.size(); ++q) total += nll[q], g_total += grad[q];
    if (gradient) *gradient = g_total;
    return total;
}

std::vector<double> action_policy(const graph::RoadGraph& g, const graph::FeatureMatrices& f,
                                  const Eigen::VectorXd& theta, EdgeIndex e, EdgeIndex d) {
    Eigen::VectorXd edge_cost, transition_cost;
    graph::costs(f, theta, edge_cost, transition_cost);
    const auto first_out = g.first_out();
    const auto targets = g.transition_targets();
    std::vector<std::uint32_t> needed;
    for (auto t = first_out[e.value()]; t < first_out[e.value() + 1]; ++t)
        needed.push_back(targets[t]);
    DestinationValues v(g);
    v.solve(f, edge_cost, transition_cost, d, needed, false);
    std::vector<double> q, p;
    double lowest = kInf;
    for (auto t = first_out[e.value()]; t < first_out[e.value() + 1]; ++t) {
        const auto a = targets[t];
        q.push_back(v.settled(a) ? transition_cost[t] + edge_cost[a] + v.value(a) : kInf);
        lowest = std::min(lowest, q.back());
    }
    double sum = 0;
    for (double x : q) sum += x < kInf ? std::exp(lowest - x) : 0.0;
    for (double x : q) p.push_back(x < kInf ? std::exp(lowest - x) / sum : 0.0);
    return p;
}

ActionResult fit_action_model(const graph::RoadGraph& g, const graph::FeatureMatrices& f,
                              const std::vector<maxent::Trip>& trips, const ActionOptions& o) {
    const auto k = static_cast<Eigen::Index>(f.size());
    const Eigen::VectorXd scale = feature_scale(expert_features(g, f, trips));
    const double n = static_cast<double>(std::max<std::size_t>(trips.size(), 1));
    int evaluations = 0;
    // per trip, in u = theta * scale (one unit of u moves a trip's cost by about one)
    const auto objective = [&](const Eigen::VectorXd& u, Eigen::VectorXd& grad) {
        Eigen::VectorXd gt;
        const double value = action_nll(g, f, u.cwiseQuotient(scale), trips, &gt, o.threads) / n;
        grad = gt.cwiseQuotient(scale) / n;
        ++evaluations;
        return value;
    };
    LBFGSpp::LBFGSBParam<double> param;
    param.epsilon = 1e-6;
    param.epsilon_rel = 0;
    param.past = 1;
    param.delta = 1e-9;
    param.max_iterations = o.max_iterations;
    param.max_linesearch = 40;
    LBFGSpp::LBFGSBSolver<double> solver(param);
    Eigen::VectorXd u = Eigen::VectorXd::Ones(k);
    double fx = 0;
    ActionResult r;
    try {
        r.iterations = solver.minimize(objective, u, fx, Eigen::VectorXd::Zero(k),
                                       Eigen::VectorXd::Constant(k, kInf));
        r.status = r.iterations < o.max_iterations ? "converged" : "iteration_limit";
    } catch (const std::exception&) {
        // the line search stops at a kink of V (two least-cost routes swap); u is its last point
        r.status = "line_search_failed";
    }
    r.theta = u.cwiseQuotient(scale);
    Eigen::VectorXd grad;
    r.nll_per_trip = objective(u, grad);
    r.evaluations = evaluations;
    if (o.progress)
        *o.progress << "action: " << evaluations << " evaluations, NLL per trip "
                    << std::setprecision(5) << r.nll_per_trip << " (" << r.status << ")\n";
    return r;
}

}  // namespace routepref::baselines
