#pragma once
// The learners of inverse RL behind one interface, as baselines of MaxEnt (maxent/) on the same
// features, trips and splits. docs/learners.md gives each one's objective, algorithm and how it
// is mapped onto an edge graph whose trips each have their own destination.
//
// Every learner's model answers route questions through a cost per edge entered and per
// transition taken (predict::RouteModel): the linear learners through weights per feature, the
// Markov model through -log of its counted next-edge probabilities, LEARCH through its trees. What
// a learner keeps beyond the weights (the Markov model's counts, the policies Abbeel-Ng's and
// MWAL's mixtures are made of, BIRL's posterior) is its JSON `parameters`, stored with the model.
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "graph/features.hpp"
#include "graph/road_graph.hpp"
#include "graph/shortest_path.hpp"
#include "maxent/likelihood.hpp"

namespace routepref::baselines {

// The learners `train --learner` takes, MaxEnt first. MaxEnt itself is trained by
// pipeline::train_into (its λ grid, checkpoints and standard errors); learn() runs the others.
const std::vector<std::string>& learner_names();
// Throws std::invalid_argument naming the learner and listing the known ones.
void check_learner(const std::string& name);

// How a learner's model gives the probability of a route, for held-out NLL.
enum class RouteProbability {
    path_sums,     // exp(-cost) / Z(o, d) over the route costs: MaxEnt, BIRL, Markov
    local_policy,  // a product of next-edge probabilities of its own: the action-based model
    none,          // no distribution over routes: the margin and game-theoretic learners
};
RouteProbability route_probability(const std::string& learner);
// Whether its model has weights per feature (Markov's, LEARCH's and OptV's are their
// parameters).
bool has_weights(const std::string& learner);
// Whether its routes come from a cost per move (route_costs); OptV's values, and so its
// routes, depend on the destination: it routes with own_router.
bool has_route_costs(const std::string& learner);
// Whether its costs charge the move cost (stored as the model's `move_cost`; else 0).
bool uses_move_cost(const std::string& learner);

struct Problem {
    const graph::RoadGraph& graph;
    // Features with the move cost of maxent/move_cost.hpp. The learners with a likelihood
    // (action, BIRL) charge it, as MaxEnt does; the margin and game learners plan without it,
    // since their weights have no scale of their own for a fixed cost per move to be set
    // against (uses_move_cost).
    const graph::FeatureMatrices& features;
    const std::vector<maxent::Trip>& train;
    int threads = 0;  // <= 0: all cores
    std::ostream* progress = nullptr;
    std::uint64_t seed = 1;
};

struct Learned {
    Eigen::VectorXd theta;  // per feature, ordered as features.names (zeros: see has_weights)
    nlohmann::json parameters = nlohmann::json::object();  // stored beside the weights
    nlohmann::json report = nlohmann::json::object();      // iterations, distances, ...
};

// Runs one of the learners other than "maxent". Deterministic for a fixed seed, whatever the
// thread count.
Learned learn(const std::string& learner, const Problem& problem);

// The route costs of a learner's model; std::invalid_argument for OptV.
graph::RouteCosts route_costs(const std::string& learner, const graph::RoadGraph& graph,
                              const graph::FeatureMatrices& features, const Eigen::VectorXd& theta,
                              const nlohmann::json& parameters);

// -log P(trip) summed over trips under a learner whose route probability is local_policy.
double local_policy_nll(const std::string& learner, const graph::RoadGraph& graph,
                        const graph::FeatureMatrices& features, const Eigen::VectorXd& theta,
                        const nlohmann::json& parameters, const std::vector<maxent::Trip>& trips,
                        int threads = 0);

// The most likely route of a learner without route costs (OptV), from one edge to another;
// graph and features are kept by reference.
using Router =
    std::function<std::optional<graph::Path>(graph::EdgeIndex from, graph::EdgeIndex to)>;
Router own_router(const std::string& learner, const graph::RoadGraph& graph,
                  const graph::FeatureMatrices& features, const nlohmann::json& parameters);

}  // namespace routepref::baselines
