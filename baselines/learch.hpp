#pragma once
// LEARCH (Ratliff, Silver & Bagnell 2009): maximum margin planning with a cost that is not
// linear in the features, learned by exponentiated functional gradient boosting.
//
// The cost of a move (transition t onto edge a) is c(t) = exp(F(x_t)), where x_t holds the
// features of the move (a's edge features and t's transition features, scaled as in
// apprenticeship.hpp) and F = log c_0 + sum_i eta_i h_i is a sum of regression trees: the
// costs stay positive whatever the trees say. c_0 is the equal-weights linear cost. Each
// iteration plans every trip loss-augmented (mmp.hpp's loss and search), and fits a regression
// tree h_i (CART, depth 3, weighted least squares) to the functional gradient's sign on the
// moves it touches: -1 on moves of the demonstrated routes (their cost should fall), +1 on
// moves of the loss-augmented routes (theirs should rise), weighted by how often each was
// used. The step is eta_i = eta_0 / sqrt(i). The iterate with the smallest hinge is kept.
//
// The one learner here whose cost is not linear in the features: it can learn, for instance,
// that a left turn is dear only onto a residential street.
#include <Eigen/Core>
#include <iosfwd>
#include <nlohmann/json.hpp>
#include <vector>

#include "graph/features.hpp"
#include "graph/road_graph.hpp"
#include "maxent/likelihood.hpp"

namespace routepref::baselines {

// A regression tree: node 0 is the root; a leaf has feature -1.
struct RegressionTree {
    struct Node {
        int feature = -1;
        double threshold = 0;  // x[feature] <= threshold: left
        int left = -1, right = -1;
        double value = 0;
    };
    std::vector<Node> nodes;
    double operator()(const Eigen::Ref<const Eigen::RowVectorXd>& x) const;
};
// Weighted least squares CART on rows of x; at most `depth` levels of splits, each leaf
// holding a weight of at least min_leaf.
RegressionTree fit_tree(const Eigen::MatrixXd& x, const Eigen::VectorXd& y,
                        const Eigen::VectorXd& weight, int depth, double min_leaf = 1);

// The move features x_t of every transition (rows), scaled by `scale`.
Eigen::MatrixXd move_features(const graph::RoadGraph& graph, const graph::FeatureMatrices& features,
                              const Eigen::VectorXd& scale);

struct LearchModel {
    Eigen::VectorXd scale, start;  // per feature: the scale and c_0's weights
    std::vector<std::pair<double, RegressionTree>> trees;  // (eta_i, h_i)
    // The cost of every transition (edges themselves cost 0: a move's cost is all in c(t)).
    graph::RouteCosts costs(const graph::RoadGraph& graph,
                            const graph::FeatureMatrices& features) const;
};
nlohmann::json to_json(const LearchModel& model);
// Throws std::invalid_argument on a model that does not fit `features` features or whose trees
// are not trees (a split on no feature, a child before its parent).
LearchModel learch_from_json(const nlohmann::json& j, std::size_t features);

struct LearchOptions {
    int iterations = 30;
    double eta = 0.5;
    int depth = 3;
    double margin = 1;
    int threads = 0;
    std::ostream* progress = nullptr;
};
struct LearchResult {
    LearchModel model;
    std::vector<double> hinge;  // mean hinge per iteration (the start's first)
};
LearchResult learch(const graph::RoadGraph& graph, const graph::FeatureMatrices& features,
                    const std::vector<maxent::Trip>& trips, const LearchOptions& options);

}  // namespace routepref::baselines
