#include "baselines/learch.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <iomanip>
#include <numeric>
#include <ostream>
#include <stdexcept>
#include <string>

#include "baselines/mmp.hpp"
#include "baselines/planning.hpp"

namespace routepref::baselines {

using nlohmann::json;

double RegressionTree::operator()(const Eigen::Ref<const Eigen::RowVectorXd>& x) const {
    if (nodes.empty()) return 0;
    int i = 0;
    while (nodes[static_cast<std::size_t>(i)].feature >= 0) {
        const auto& n = nodes[static_cast<std::size_t>(i)];
        i = x[n.feature] <= n.threshold ? n.left : n.right;
    }
    return nodes[static_cast<std::size_t>(i)].value;
}

RegressionTree fit_tree(const Eigen::MatrixXd& x, const Eigen::VectorXd& y,
                        const Eigen::VectorXd& weight, int depth, double min_leaf) {
    RegressionTree tree;
    std::vector<Eigen::Index> all(static_cast<std::size_t>(x.rows()));
    std::iota(all.begin(), all.end(), 0);
    // grows node `at` on the rows `rows`, `levels` more splits allowed
    std::function<void(int, std::vector<Eigen::Index>, int)> grow =
        [&](int at, std::vector<Eigen::Index> rows, int levels) {
            double w = 0, wy = 0;
            for (auto r : rows) w += weight[r], wy += weight[r] * y[r];
            tree.nodes[static_cast<std::size_t>(at)].value = w > 0 ? wy / w : 0;
            if (levels == 0 || rows.size() < 2) return;
            // the split with the largest fall in weighted squared error: maximise
            // (sum wy)^2 / w on each side
            double best_gain = 1e-12 * std::max(1.0, wy * wy / std::max(w, 1e-300));
            int best_feature = -1;
            double best_threshold = 0;
            const double parent = w > 0 ? wy * wy / w : 0;
            for (Eigen::Index f = 0; f < x.cols(); ++f) {
                std::sort(rows.begin(), rows.end(), [&](auto a, auto b) {
                    return x(a, f) < x(b, f) || (x(a, f) == x(b, f) && a < b);
                });
                double lw = 0, lwy = 0;
                for (std::size_t i = 0; i + 1 < rows.size(); ++i) {
                    lw += weight[rows[i]], lwy += weight[rows[i]] * y[rows[i]];
                    if (x(rows[i], f) == x(rows[i + 1], f)) continue;
                    const double rw = w - lw, rwy = wy - lwy;
                    if (lw < min_leaf || rw < min_leaf) continue;
                    const double gain = lwy * lwy / lw + rwy * rwy / rw - parent;
                    if (gain > best_gain)
                        best_gain = gain, best_feature = static_cast<int>(f),
                        best_threshold = 0.5 * (x(rows[i], f) + x(rows[i + 1], f));
                }
            }
            if (best_feature < 0) return;
            std::vector<Eigen::Index> left, right;
            for (auto r : rows) (x(r, best_feature) <= best_threshold ? left : right).push_back(r);
            const int l = static_cast<int>(tree.nodes.size());
            tree.nodes.resize(tree.nodes.size() + 2);
            auto& node = tree.nodes[static_cast<std::size_t>(at)];
            node.feature = best_feature, node.threshold = best_threshold;
            node.left = l, node.right = l + 1;
            grow(l, std::move(left), levels - 1);
            grow(l + 1, std::move(right), levels - 1);
        };
    tree.nodes.resize(1);
    grow(0, all, depth);
    return tree;
}

Eigen::MatrixXd move_features(const graph::RoadGraph& graph, const graph::FeatureMatrices& f,
                              const Eigen::VectorXd& scale) {
    const auto n = static_cast<Eigen::Index>(graph.num_transitions());
    Eigen::MatrixXd x = Eigen::MatrixXd::Zero(n, static_cast<Eigen::Index>(f.size()));
    const auto targets = graph.transition_targets();
    for (Eigen::Index t = 0; t < n; ++t) {
        for (std::size_t j = 0; j < f.edge_columns.size(); ++j)
            x(t, f.edge_columns[j]) = f.edge(targets[t], static_cast<Eigen::Index>(j));
        for (std::size_t j = 0; j < f.transition_columns.size(); ++j)
            x(t, f.transition_columns[j]) = f.transition(t, static_cast<Eigen::Index>(j));
    }
    return x * scale.cwiseInverse().asDiagonal();
}

namespace {
// log c per transition from the move features
Eigen::VectorXd log_costs(const LearchModel& m, const Eigen::MatrixXd& x) {
    Eigen::VectorXd c = (x * m.start).cwiseMax(1e-6).array().log();
    for (const auto& [eta, h] : m.trees)
        for (Eigen::Index t = 0; t < x.rows(); ++t) c[t] += eta * h(x.row(t));
    return c;
}
}  // namespace

graph::RouteCosts LearchModel::costs(const graph::RoadGraph& graph,
                                     const graph::FeatureMatrices& features) const {
    return {Eigen::VectorXd::Zero(static_cast<Eigen::Index>(graph.num_edges())),
            log_costs(*this, move_features(graph, features, scale)).array().exp()};
}

json to_json(const LearchModel& m) {
    json trees = json::array();
    for (const auto& [eta, h] : m.trees) {
        json nodes = json::array();
        for (const auto& n : h.nodes)
            nodes.push_back({n.feature, n.threshold, n.left, n.right, n.value});
        trees.push_back({{"eta", eta}, {"nodes", nodes}});
    }
    return {{"scale", std::vector<double>(m.scale.data(), m.scale.data() + m.scale.size())},
            {"start", std::vector<double>(m.start.data(), m.start.data() + m.start.size())},
            {"trees", trees}};
}

LearchModel learch_from_json(const json& j, std::size_t features) {
    const auto fail = [](const std::string& what) {
        throw std::invalid_argument("LEARCH model: " + what);
    };
    LearchModel m;
    const auto scale = j.at("scale").get<std::vector<double>>();
    const auto start = j.at("start").get<std::vector<double>>();
    if (scale.size() != features || start.size() != features)
        fail("scale and start need one value per feature (" + std::to_string(features) + ")");
    for (std::size_t i = 0; i < features; ++i)
        if (!(scale[i] > 0) || !std::isfinite(scale[i]) || !(start[i] >= 0) ||
            !std::isfinite(start[i]))
            fail("scale must be positive and start non-negative, both finite");
    m.scale = Eigen::Map<const Eigen::VectorXd>(scale.data(), static_cast<Eigen::Index>(features));
    m.start = Eigen::Map<const Eigen::VectorXd>(start.data(), static_cast<Eigen::Index>(features));
    for (const auto& t : j.at("trees")) {
        RegressionTree h;
        for (const auto& n : t.at("nodes"))
            h.nodes.push_back({n.at(0).get<int>(), n.at(1).get<double>(), n.at(2).get<int>(),
                               n.at(3).get<int>(), n.at(4).get<double>()});
        // children come after their parent (as fit_tree makes them): no walk can loop
        const auto size = static_cast<int>(h.nodes.size());
        if (size == 0) fail("a tree without nodes");
        for (int i = 0; i < size; ++i) {
            const auto& n = h.nodes[static_cast<std::size_t>(i)];
            if (!std::isfinite(n.value) || !std::isfinite(n.threshold)) fail("a value not finite");
            if (n.feature == -1) continue;
            if (n.feature < 0 || n.feature >= static_cast<int>(features) || n.left <= i ||
                n.right <= i || n.left >= size || n.right >= size)
                fail("node " + std::to_string(i) + " splits on no feature or has no children");
        }
        const double eta = t.at("eta").get<double>();
        if (!std::isfinite(eta)) fail("a step not finite");
        m.trees.emplace_back(eta, std::move(h));
    }
    return m;
}

LearchResult learch(const graph::RoadGraph& graph, const graph::FeatureMatrices& features,
                    const std::vector<maxent::Trip>& trips, const LearchOptions& o) {
    const auto k = static_cast<Eigen::Index>(features.size());
    LearchResult r;
    LearchModel& m = r.model;
    m.scale = feature_scale(expert_features(graph, features, trips));
    m.start = Eigen::VectorXd::Constant(k, 1.0 / std::sqrt(static_cast<double>(k)));
    const Eigen::MatrixXd x = move_features(graph, features, m.scale);
    // the moves of the demonstrated routes, counted once per use
    std::vector<double> expert(graph.num_transitions(), 0);
    for (const auto& trip : trips)
        for (std::size_t i = 1; i < trip.edges.size(); ++i)
            expert[graph.find_transition(trip.edges[i - 1], trip.edges[i])->value()] += 1;
    const double n = static_cast<double>(std::max<std::size_t>(trips.size(), 1));
    std::size_t best_trees = 0;
    double best = INFINITY;
    for (int i = 0; i <= o.iterations; ++i) {
        const graph::RouteCosts costs{
            Eigen::VectorXd::Zero(static_cast<Eigen::Index>(graph.num_edges())),
            log_costs(m, x).array().exp()};
        const auto hinges = loss_augmented_hinges(graph, costs, trips, o.margin, o.threads);
        double hinge = 0;
        std::vector<double> gradient = expert;  // expert moves - planned moves, negated below
        for (const auto& h : hinges) {
            hinge += h.value / n;
            for (std::size_t s = 1; s < h.route.size(); ++s)
                gradient[graph.find_transition(h.route[s - 1], h.route[s])->value()] -= 1;
        }
        r.hinge.push_back(hinge);
        if (hinge < best) best = hinge, best_trees = m.trees.size();
        if (o.progress && (i % 10 == 0 || i == o.iterations))
            *o.progress << "learch iteration " << i << ": hinge " << std::setprecision(5) << hinge
                        << "\n";
        if (i == o.iterations || hinge == 0) break;
        // targets: -1 where the expert's moves outnumber the planned ones, +1 where not
        std::vector<Eigen::Index> rows;
        for (std::size_t t = 0; t < gradient.size(); ++t)
            if (gradient[t] != 0) rows.push_back(static_cast<Eigen::Index>(t));
        if (rows.empty()) break;
        Eigen::MatrixXd xs(static_cast<Eigen::Index>(rows.size()), k);
        Eigen::VectorXd y(xs.rows()), w(xs.rows());
        for (Eigen::Index j = 0; j < xs.rows(); ++j) {
            const auto t = rows[static_cast<std::size_t>(j)];
            xs.row(j) = x.row(t);
            y[j] = gradient[static_cast<std::size_t>(t)] > 0 ? -1.0 : 1.0;
            w[j] = std::abs(gradient[static_cast<std::size_t>(t)]);
        }
        m.trees.emplace_back(o.eta / std::sqrt(static_cast<double>(i + 1)),
                             fit_tree(xs, y, w, o.depth));
    }
    m.trees.resize(best_trees);
    return r;
}

}  // namespace routepref::baselines
