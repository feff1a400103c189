#include "baselines/learner.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "baselines/action.hpp"
#include "baselines/apprenticeship.hpp"
#include "baselines/birl.hpp"
#include "baselines/learch.hpp"
#include "baselines/lp.hpp"
#include "baselines/markov.hpp"
#include "baselines/mmp.hpp"
#include "baselines/mwal.hpp"
#include "baselines/optv.hpp"

namespace routepref::baselines {

using nlohmann::json;

const std::vector<std::string>& learner_names() {
    static const std::vector<std::string> names = {"maxent",    "markov", "lp",     "projection",
                                                   "maxmargin", "mmp",    "learch", "mwal",
                                                   "action",    "birl",   "optv"};
    return names;
}

void check_learner(const std::string& name) {
    const auto& names = learner_names();
    if (std::find(names.begin(), names.end(), name) != names.end()) return;
    std::string known;
    for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
    throw std::invalid_argument("unknown learner '" + name + "' (known: " + known + ")");
}

RouteProbability route_probability(const std::string& learner) {
    check_learner(learner);
    if (learner == "maxent" || learner == "birl" || learner == "markov")
        return RouteProbability::path_sums;
    if (learner == "action" || learner == "optv") return RouteProbability::local_policy;
    return RouteProbability::none;
}

bool has_weights(const std::string& learner) {
    check_learner(learner);
    return learner != "markov" && learner != "learch" && learner != "optv";
}

bool has_route_costs(const std::string& learner) {
    check_learner(learner);
    return learner != "optv";
}

bool uses_move_cost(const std::string& learner) {
    check_learner(learner);
    return learner == "maxent" || learner == "birl" || learner == "action";
}

namespace {

json vector_json(const Eigen::VectorXd& v) {
    return std::vector<double>(v.data(), v.data() + v.size());
}

// A learner's options with the problem's threads and progress stream.
template <class Options>
Options run_options(const Problem& p) {
    Options o;
    o.threads = p.threads;
    o.progress = p.progress;
    return o;
}

json vectors_json(const std::vector<Eigen::VectorXd>& vs) {
    json out = json::array();
    for (const auto& v : vs) out.push_back(vector_json(v));
    return out;
}

}  // namespace

Learned learn(const std::string& learner, const Problem& p) {
    check_learner(learner);
    const auto k = static_cast<Eigen::Index>(p.features.size());
    Learned out;
    if (learner == "maxent")
        throw std::invalid_argument("maxent is trained by pipeline::train_into, not learn()");
    if (learner == "markov") {
        out.theta = Eigen::VectorXd::Zero(k);
        const auto counts = count_moves(p.graph, p.train);
        out.parameters = to_json(p.graph, counts);
        out.report = {{"alpha", counts.alpha}, {"moves", out.parameters["moves"].size()}};
    } else if (learner == "lp") {
        auto o = run_options<LpOptions>(p);
        const auto r = lp_irl(p.graph, p.features, p.train, o);
        out.theta = r.theta;
        out.parameters = {{"policies", vectors_json(r.policies)}};
        out.report = {{"objective", r.objective}, {"iterations", r.objective.size()}};
    } else if (learner == "projection" || learner == "maxmargin") {
        auto o = run_options<ApprenticeshipOptions>(p);
        o.max_margin = learner == "maxmargin";
        const auto r = apprenticeship(p.graph, p.features, p.train, o);
        out.theta = r.theta;
        out.parameters = {{"policies", vectors_json(r.policies)},
                          {"expectations", vectors_json(r.expectations)},
                          {"expert", vector_json(r.expert)}};
        if (!o.max_margin) out.parameters["mixture"] = r.mixture;
        out.report = {{"distance", r.distance},
                      {"iterations", r.distance.size()},
                      {"reached_epsilon", r.reached_epsilon}};
    } else if (learner == "mmp") {
        auto o = run_options<MmpOptions>(p);
        const auto r = max_margin_planning(p.graph, p.features, p.train, o);
        out.theta = r.theta;
        out.report = {{"objective", r.objective}, {"hinge", r.hinge}, {"lambda", o.lambda}};
    } else if (learner == "learch") {
        auto o = run_options<LearchOptions>(p);
        const auto r = learch(p.graph, p.features, p.train, o);
        out.theta = Eigen::VectorXd::Zero(k);
        out.parameters = to_json(r.model);
        out.report = {{"hinge", r.hinge}, {"trees", r.model.trees.size()}};
    } else if (learner == "optv") {
        auto o = run_options<OptvOptions>(p);
        const auto r = optv(p.graph, p.features, p.train, o);
        out.theta = Eigen::VectorXd::Zero(k);
        out.parameters = {{"value_weights", vector_json(r.model.weights)},
                          {"scale", vector_json(r.model.scale)}};
        out.report = {{"train_nll_per_trip", r.nll_per_trip},
                      {"iterations", r.iterations},
                      {"status", r.status}};
    } else if (learner == "mwal") {
        auto o = run_options<MwalOptions>(p);
        const auto r = mwal(p.graph, p.features, p.train, o);
        out.theta = r.theta;
        out.parameters = {{"policies", vectors_json(r.policies)},
                          {"expectations", vectors_json(r.expectations)},
                          {"expert", vector_json(r.expert)}};
        out.report = {{"game_value", r.game_value}, {"rounds", r.policies.size()}};
    } else if (learner == "action") {
        auto o = run_options<ActionOptions>(p);
        const auto r = fit_action_model(p.graph, p.features, p.train, o);
        out.theta = r.theta;
        out.report = {{"train_nll_per_trip", r.nll_per_trip},
                      {"evaluations", r.evaluations},
                      {"status", r.status}};
    } else if (learner == "birl") {
        const maxent::Likelihood likelihood(p.graph, p.features, p.train);
        auto o = run_options<BirlOptions>(p);
        o.seed = p.seed;
        const auto r = bayesian_irl(likelihood, p.features, o);
        out.theta = r.mean;
        out.parameters = {{"posterior_mean", vector_json(r.mean)},
                          {"posterior_sd", vector_json(r.sd)},
                          {"interval_95", {vector_json(r.lower), vector_json(r.upper)}},
                          {"start", vector_json(r.start)}};
        out.report = {
            {"acceptance", r.acceptance}, {"samples", r.chain.size()}, {"burn_in", o.burn_in}};
    }
    return out;
}

graph::RouteCosts route_costs(const std::string& learner, const graph::RoadGraph& graph,
                              const graph::FeatureMatrices& features, const Eigen::VectorXd& theta,
                              const json& parameters) {
    graph::RouteCosts c;
    if (!has_route_costs(learner))
        throw std::invalid_argument(learner +
                                    "'s routes depend on the destination beyond a cost "
                                    "per move: only eval answers for it");
    if (learner == "learch")
        return learch_from_json(parameters, features.size()).costs(graph, features);
    if (learner == "markov") {
        const auto counts = markov_from_json(graph, parameters);
        c.edge = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(graph.num_edges()));
        c.transition = -move_probabilities(graph, counts).array().log();
        return c;
    }
    check_learner(learner);
    if (uses_move_cost(learner))
        graph::costs(features, theta, c.edge, c.transition);
    else
        graph::weight_costs(features, theta, c.edge, c.transition);
    return c;
}

namespace {
OptvModel optv_model(const json& parameters, std::size_t features) {
    const auto w = parameters.at("value_weights").get<std::vector<double>>();
    const auto s = parameters.at("scale").get<std::vector<double>>();
    bool valid = w.size() == features && s.size() == features;
    for (std::size_t i = 0; valid && i < features; ++i)
        valid = std::isfinite(w[i]) && std::isfinite(s[i]) && s[i] > 0;
    if (!valid)
        throw std::invalid_argument(
            "OptV model: value_weights and scale need one finite value "
            "per feature (" +
            std::to_string(features) + "), scale positive");
    return {Eigen::Map<const Eigen::VectorXd>(w.data(), static_cast<Eigen::Index>(w.size())),
            Eigen::Map<const Eigen::VectorXd>(s.data(), static_cast<Eigen::Index>(s.size()))};
}
}  // namespace

double local_policy_nll(const std::string& learner, const graph::RoadGraph& graph,
                        const graph::FeatureMatrices& features, const Eigen::VectorXd& theta,
                        const json& parameters, const std::vector<maxent::Trip>& trips,
                        int threads) {
    if (route_probability(learner) != RouteProbability::local_policy)
        throw std::invalid_argument("learner '" + learner + "' has no local policy");
    if (learner == "optv")
        return optv_nll(graph, features, optv_model(parameters, features.size()), trips, nullptr,
                        threads);
    return action_nll(graph, features, theta, trips, nullptr, threads);
}

Router own_router(const std::string& learner, const graph::RoadGraph& graph,
                  const graph::FeatureMatrices& features, const json& parameters) {
    if (learner != "optv")
        throw std::invalid_argument("learner '" + learner + "' routes by its costs per move");
    return [&graph, &features, model = optv_model(parameters, features.size())](
               graph::EdgeIndex from, graph::EdgeIndex to) {
        return optv_route(graph, features, model, from, to);
    };
}

}  // namespace routepref::baselines
