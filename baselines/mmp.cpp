#include "baselines/mmp.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <ostream>
#include <unordered_set>

#include "baselines/planning.hpp"
#include "graph/edge_search.hpp"

namespace routepref::baselines {

using graph::EdgeIndex;
using graph::EdgeSearch;

double route_loss(const graph::RoadGraph& graph, const std::vector<EdgeIndex>& trip,
                  const std::vector<EdgeIndex>& route, double margin) {
    const std::unordered_set<EdgeIndex> used(route.begin(), route.end());
    double total = 0, missed = 0;
    for (std::size_t i = 1; i < trip.size(); ++i) {
        total += graph.length_m(trip[i]);
        if (!used.contains(trip[i])) missed += graph.length_m(trip[i]);
    }
    return total > 0 ? margin * missed / total : 0.0;
}

std::vector<Hinge> mmp_hinges(const graph::RoadGraph& graph, const graph::FeatureMatrices& features,
                              const Eigen::VectorXd& theta, const std::vector<maxent::Trip>& trips,
                              double margin, int threads) {
    graph::RouteCosts costs;
    graph::weight_costs(features, theta, costs.edge, costs.transition);
    return loss_augmented_hinges(graph, costs, trips, margin, threads);
}

std::vector<Hinge> loss_augmented_hinges(const graph::RoadGraph& graph,
                                         const graph::RouteCosts& costs,
                                         const std::vector<maxent::Trip>& trips, double margin,
                                         int threads) {
    const auto& edge_cost = costs.edge;
    const auto& transition_cost = costs.transition;
    std::vector<Hinge> out(trips.size());
    const int n = threads > 0 ? threads : omp_get_max_threads();
#pragma omp parallel num_threads(n)
    {
        EdgeSearch search(graph);
        std::vector<double> extra(graph.num_edges(), 0.0);
#pragma omp for schedule(dynamic)
        for (std::size_t i = 0; i < trips.size(); ++i) {
            const auto& trip = trips[i].edges;
            double length = 0;
            for (std::size_t j = 1; j < trip.size(); ++j) length += graph.length_m(trip[j]);
            for (std::size_t j = 1; j < trip.size(); ++j)
                extra[trip[j].value()] = length > 0 ? margin * graph.length_m(trip[j]) / length : 0;
            const auto cost = [&](std::uint32_t t, std::uint32_t a) {
                return transition_cost[t] + edge_cost[a] + extra[a];
            };
            const auto destination = trip.back();
            search.start_at(trip.front());
            search.run(
                cost, [](std::uint32_t) { return 0.0; },
                [&](EdgeIndex e, double) {
                    return e == destination ? EdgeSearch::Next::stop : EdgeSearch::Next::expand;
                });
            auto& h = out[i];
            for (auto e = destination; e.valid(); e = search.parent(e)) h.route.push_back(e);
            std::reverse(h.route.begin(), h.route.end());
            double demonstrated = 0;
            for (std::size_t j = 1; j < trip.size(); ++j) {
                const auto t = graph.find_transition(trip[j - 1], trip[j]);
                demonstrated += transition_cost[t->value()] + edge_cost[trip[j].value()];
            }
            // min_z w.f(z) - L_i(z) = search distance - margin; the trip itself is a z
            h.value = std::max(0.0, demonstrated - (search.distance(destination) - margin));
            for (std::size_t j = 1; j < trip.size(); ++j) extra[trip[j].value()] = 0;
        }
    }
    return out;
}

MmpResult max_margin_planning(const graph::RoadGraph& graph, const graph::FeatureMatrices& features,
                              const std::vector<maxent::Trip>& trips, const MmpOptions& o) {
    const auto k = static_cast<Eigen::Index>(features.size());
    const Eigen::VectorXd scale = feature_scale(expert_features(graph, features, trips));
    std::vector<Eigen::VectorXd> demonstrated;
    for (const auto& t : trips)
        demonstrated.push_back(
            maxent::path_features(graph, features, t.edges).cwiseQuotient(scale));
    const double n = static_cast<double>(std::max<std::size_t>(trips.size(), 1));
    // the objective and a subgradient at scaled weights w
    const auto evaluate = [&](const Eigen::VectorXd& w, Eigen::VectorXd& gradient) {
        const auto hinges =
            mmp_hinges(graph, features, w.cwiseQuotient(scale), trips, o.margin, o.threads);
        gradient = o.lambda * w;
        double hinge = 0;
        for (std::size_t i = 0; i < trips.size(); ++i) {
            hinge += hinges[i].value / n;
            if (hinges[i].value > 0)
                gradient +=
                    (demonstrated[i] -
                     maxent::path_features(graph, features, hinges[i].route).cwiseQuotient(scale)) /
                    n;
        }
        return std::pair(hinge + 0.5 * o.lambda * w.squaredNorm(), hinge);
    };
    MmpResult r;
    Eigen::VectorXd w = Eigen::VectorXd::Constant(k, 1.0 / std::sqrt(static_cast<double>(k)));
    Eigen::VectorXd gradient;
    auto [value, hinge] = evaluate(w, gradient);
    Eigen::VectorXd best = w;
    double best_value = value;
    r.hinge = hinge;
    const double eta0 = gradient.norm() > 0 ? o.step * w.norm() / gradient.norm() : 0.0;
    for (int t = 1; t <= o.iterations && eta0 > 0; ++t) {
        w = (w - eta0 / std::sqrt(static_cast<double>(t)) * gradient).cwiseMax(0.0);
        std::tie(value, hinge) = evaluate(w, gradient);
        r.objective.push_back(value);
        if (value < best_value) best = w, best_value = value, r.hinge = hinge;
        if (o.progress && (t % 10 == 0 || t == o.iterations))
            *o.progress << "mmp iteration " << t << ": objective " << std::setprecision(5) << value
                        << ", hinge " << hinge << "\n";
        if (hinge == 0 && o.lambda == 0) break;
    }
    r.theta = best.cwiseQuotient(scale);
    return r;
}

}  // namespace routepref::baselines
