#include "maxent/origin_solver.hpp"

#include <cmath>
#include <limits>
#include <queue>

namespace routepref::maxent {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}

OriginSolver::OriginSolver(const graph::RoadGraph& graph)
    : m_graph(graph),
      m_pot(graph.num_edges(), kInf),
      m_x(graph.num_edges(), 0.0),
      m_weight(graph.num_transitions(), 0.0),
      m_log(graph.num_edges(), -kInf) {}

PassStatus OriginSolver::solve(const Eigen::VectorXd& edge_cost,
                               const Eigen::VectorXd& transition_cost, std::uint32_t origin,
                               const SolverOptions& options) {
    const auto first_out = m_graph.first_out();
    const auto targets = m_graph.transition_targets();
    const auto first_in = m_graph.first_in();
    const auto in_t = m_graph.in_transitions();
    for (auto a : m_order) m_pot[a] = kInf, m_x[a] = 0, m_log[a] = -kInf;
    m_order.clear();

    using Item = std::pair<double, std::uint32_t>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
    m_pot[origin] = 0;
    queue.emplace(0.0, origin);
    while (!queue.empty()) {
        const auto [p, k] = queue.top();
        queue.pop();
        if (p > m_pot[k]) continue;
        m_order.push_back(k);
        for (auto t = first_out[k]; t < first_out[k + 1]; ++t) {
            const auto a = targets[t];
            const double d = p + transition_cost[t] + edge_cost[a];
            if (d < m_pot[a]) {
                m_pot[a] = d;
                queue.emplace(d, a);
            }
        }
    }
    // scaled weights of the moves into each reachable edge (all their sources are reachable)
    for (auto a : m_order)
        for (auto i = first_in[a]; i < first_in[a + 1]; ++i) {
            const auto t = in_t[i];
            const auto k = m_graph.transition_source(graph::TransitionIndex(t)).value();
            m_weight[t] = m_pot[k] < kInf
                              ? std::exp(-(transition_cost[t] + edge_cost[a] + m_pot[k] - m_pot[a]))
                              : 0.0;
        }
    for (int sweep = 1;; ++sweep) {
        double change = 0;
        for (auto a : m_order) {
            double s = a == origin ? 1.0 : 0.0;
            for (auto i = first_in[a]; i < first_in[a + 1]; ++i) {
                const auto t = in_t[i];
                s +=
                    m_weight[t] * m_x[m_graph.transition_source(graph::TransitionIndex(t)).value()];
            }
            change = std::max(change, (s - m_x[a]) / s);
            m_x[a] = s;
        }
        if (change <= options.tolerance) break;
        if (sweep >= options.max_sweeps || !(change < kInf)) return PassStatus::diverged;
    }
    for (auto a : m_order) m_log[a] = std::log(m_x[a]) - m_pot[a];
    return PassStatus::converged;
}

}  // namespace routepref::maxent
