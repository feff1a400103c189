#include "maxent/move_cost.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace routepref::maxent {

double convergent_move_cost(const graph::RoadGraph& graph) {
    constexpr double kMargin = 0.1;
    const std::size_t n = graph.num_edges();
    const auto first_out = graph.first_out();
    const auto targets = graph.transition_targets();
    // Power iteration with B = (A + I) / 2 (same eigenvector, no periodic oscillation), x > 0
    // throughout; stop when the Collatz-Wielandt bounds min_k and max_k of (A x)_k / x_k are
    // within 0.1 % of each other, or after 1000 iterations: the upper bound is valid anyway.
    std::vector<double> x(n, 1.0), ax(n);
    double upper = 0, previous = std::numeric_limits<double>::infinity();
    for (int it = 0; it < 1000; ++it) {
        double lower = std::numeric_limits<double>::infinity(), top = 0;
        upper = 0;
        for (std::size_t k = 0; k < n; ++k) {
            double s = 0;
            for (auto t = first_out[k]; t < first_out[k + 1]; ++t) s += x[targets[t]];
            ax[k] = s;
            upper = std::max(upper, s / x[k]);
            lower = std::min(lower, s / x[k]);
        }
        if (upper <= 0) return 0;  // no moves at all
        // converged, or (on a network that is not strongly connected, where the lower bound
        // means nothing) the upper bound has stopped improving
        if (upper - lower <= 1e-3 * upper || (it >= 50 && previous - upper <= 1e-7 * upper)) break;
        previous = upper;
        for (std::size_t k = 0; k < n; ++k) top = std::max(top, x[k] = (ax[k] + x[k]) / 2);
        for (auto& v : x) v /= top;
    }
    return std::max(0.0, std::log(upper)) + kMargin;
}

graph::FeatureMatrices model_features(const graph::RoadGraph& graph,
                                      const std::vector<std::string>& names, double move_cost) {
    auto f = graph::compute_features(graph, names);
    f.move_cost = move_cost;
    return f;
}

}  // namespace routepref::maxent
