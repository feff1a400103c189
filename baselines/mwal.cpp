#include "baselines/mwal.hpp"

#include <cmath>
#include <iomanip>
#include <ostream>

#include "baselines/planning.hpp"

namespace routepref::baselines {

MwalResult mwal(const graph::RoadGraph& graph, const graph::FeatureMatrices& features,
                const std::vector<maxent::Trip>& trips, const MwalOptions& o) {
    const auto k = static_cast<Eigen::Index>(features.size());
    const Eigen::VectorXd raw_expert = expert_features(graph, features, trips);
    const Eigen::VectorXd scale = feature_scale(raw_expert);
    MwalResult r;
    r.expert = raw_expert.cwiseQuotient(scale);
    const int rounds = std::max(o.rounds, 1);
    const double beta =
        1 /
        (1 + std::sqrt(2 * std::log(static_cast<double>(std::max<Eigen::Index>(k, 2))) / rounds));
    Eigen::VectorXd weights = Eigen::VectorXd::Ones(k);
    Eigen::VectorXd edge_cost, transition_cost;
    double bound = 0;  // |mu_E - mu| is mapped onto [0, 1] with it (the game's payoff range)
    Eigen::VectorXd mubar = Eigen::VectorXd::Zero(k);
    for (int t = 0; t < rounds; ++t) {
        const Eigen::VectorXd w = weights / weights.sum();
        const Eigen::VectorXd theta = w.cwiseQuotient(scale);
        graph::weight_costs(features, theta, edge_cost, transition_cost);
        const auto routes = least_cost_routes(graph, edge_cost, transition_cost, trips, o.threads);
        const Eigen::VectorXd mu =
            mean_features(graph, features, routes, trips).cwiseQuotient(scale);
        r.policies.push_back(theta);
        r.expectations.push_back(mu);
        mubar += mu / rounds;
        const Eigen::VectorXd gain = r.expert - mu;  // the learner's payoff per feature
        if (t == 0) bound = std::max(1.0, 2 * gain.cwiseAbs().maxCoeff());
        // G in [0, 1]: nature moves its weight away from the features the learner wins on
        const Eigen::ArrayXd g = ((gain.array() / bound + 1) / 2).cwiseMax(0.0).cwiseMin(1.0);
        weights = weights.array() * g.unaryExpr([&](double x) { return std::pow(beta, x); });
        if (o.progress && ((t + 1) % 10 == 0 || t + 1 == rounds))
            *o.progress << "mwal round " << t + 1 << ": this policy's value "
                        << std::setprecision(4) << gain.minCoeff() << "\n";
    }
    r.game_value = (r.expert - mubar).minCoeff();
    std::size_t best = 0;
    for (std::size_t j = 1; j < r.expectations.size(); ++j)
        if ((r.expert - r.expectations[j]).minCoeff() >
            (r.expert - r.expectations[best]).minCoeff())
            best = j;
    r.theta = r.policies[best];
    return r;
}

}  // namespace routepref::baselines
