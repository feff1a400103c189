#pragma once
// Named features of edges and transitions. Names are stable snake_case; units:
//   travel_time   s      length / speed limit
//   length        m
//   lanes         count  lanes a car may use
//   class_<c>     0/1    1 on edges of road class c (see road_class.hpp)
//   time_<c>      s      the edge's travel time if it is of class c, else 0
//   traffic_light 0/1    1 on edges that end at a traffic light
//   turn_left, turn_right, turn_straight, turn_uturn   0/1 on transitions of that turn class
// Edge features are charged when a path enters the edge, transition features when it takes
// the transition.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "graph/road_graph.hpp"

namespace routepref::graph {

enum class FeatureKind { edge, transition };

using FeatureMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Every feature name this version knows, in a stable order.
std::vector<std::string> all_feature_names();
// Throws std::invalid_argument naming the feature (and listing the known ones) if unknown.
FeatureKind feature_kind(const std::string& name);

// The features a model uses, evaluated on one graph. Column j of `edge` is the edge feature
// edge_names[j]; likewise for transitions. `names` keeps the user's order; the weight vector
// of a model follows `names`.
struct FeatureMatrices {
    std::vector<std::string> names;
    std::vector<int> edge_columns;        // positions in `names` of the edge features
    std::vector<int> transition_columns;  // positions in `names` of the transition features
    FeatureMatrix edge;                   // num_edges x edge_columns.size()
    FeatureMatrix transition;             // num_transitions x transition_columns.size()
    // A cost charged on every move, whatever the weights (added to the cost of the edge
    // entered). 0 here; MaxEnt models set it so that no cycle is ever free
    // (maxent/move_cost.hpp).
    double move_cost = 0;

    std::size_t size() const { return names.size(); }
};

// Costs per edge entered and per transition taken (>= 0): what every route question needs.
struct RouteCosts {
    Eigen::VectorXd edge, transition;
};

FeatureMatrices compute_features(const RoadGraph& graph, const std::vector<std::string>& names);

// Per-edge and per-transition cost vectors for weights `theta` (ordered as features.names),
// the move cost included in the edge costs.
void costs(const FeatureMatrices& features, const Eigen::VectorXd& theta,
           Eigen::VectorXd& edge_cost, Eigen::VectorXd& transition_cost);
// The same without the move cost: the costs of the weights alone.
void weight_costs(const FeatureMatrices& features, const Eigen::VectorXd& theta,
                  Eigen::VectorXd& edge_cost, Eigen::VectorXd& transition_cost);

}  // namespace routepref::graph
