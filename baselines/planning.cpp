#include "baselines/planning.hpp"

#include <omp.h>

#include <algorithm>
#include <limits>
#include <map>

namespace routepref::baselines {

using graph::EdgeIndex;
using graph::EdgeSearch;

std::vector<std::pair<std::uint32_t, std::vector<std::size_t>>> group_by_destination(
    const std::vector<maxent::Trip>& trips) {
    std::map<std::uint32_t, std::vector<std::size_t>> by_destination;
    for (std::size_t i = 0; i < trips.size(); ++i)
        if (!trips[i].edges.empty()) by_destination[trips[i].edges.back().value()].push_back(i);
    return {by_destination.begin(), by_destination.end()};
}

std::vector<std::uint32_t> choice_targets(const graph::RoadGraph& graph,
                                          const std::vector<maxent::Trip>& trips,
                                          const std::vector<std::size_t>& members) {
    const auto first_out = graph.first_out();
    const auto targets = graph.transition_targets();
    std::vector<std::uint32_t> out;
    for (auto i : members)
        for (std::size_t s = 0; s + 1 < trips[i].edges.size(); ++s) {
            const auto e = trips[i].edges[s].value();
            for (auto t = first_out[e]; t < first_out[e + 1]; ++t) out.push_back(targets[t]);
        }
    return out;
}

std::vector<std::vector<EdgeIndex>> least_cost_routes(const graph::RoadGraph& graph,
                                                      const Eigen::VectorXd& edge_cost,
                                                      const Eigen::VectorXd& transition_cost,
                                                      const std::vector<maxent::Trip>& trips,
                                                      int threads) {
    const auto groups = group_by_destination(trips);  // each group is one search
    std::vector<std::vector<EdgeIndex>> routes(trips.size());
    const auto cost = [&](std::uint32_t t, std::uint32_t a) {
        return transition_cost[t] + edge_cost[a];
    };
    const int n = threads > 0 ? threads : omp_get_max_threads();
#pragma omp parallel num_threads(n)
    {
        EdgeSearch search(graph, EdgeSearch::Direction::backward);
#pragma omp for schedule(dynamic)
        for (std::size_t k = 0; k < groups.size(); ++k) {
            const auto& [destination, members] = groups[k];
            std::vector<EdgeIndex> origins;
            for (auto i : members) origins.push_back(trips[i].edges.front());
            std::sort(origins.begin(), origins.end());
            origins.erase(std::unique(origins.begin(), origins.end()), origins.end());
            std::size_t open = origins.size();
            search.start_at(EdgeIndex(destination));
            search.run(
                cost, [](std::uint32_t) { return 0.0; },
                [&](EdgeIndex e, double) {
                    if (std::binary_search(origins.begin(), origins.end(), e)) --open;
                    return open == 0 ? EdgeSearch::Next::stop : EdgeSearch::Next::expand;
                });
            for (auto i : members) {
                auto e = trips[i].edges.front();
                if (search.distance(e) == EdgeSearch::kInf) continue;
                auto& route = routes[i];
                route.push_back(e);
                while (e.value() != destination) route.push_back(e = search.parent(e));
            }
        }
    }
    return routes;
}

DestinationValues::DestinationValues(const graph::RoadGraph& graph)
    : m_graph(graph),
      m_search(graph, EdgeSearch::Direction::backward),
      m_position(graph.num_edges(), kNone) {}

void DestinationValues::solve(const graph::FeatureMatrices& f, const Eigen::VectorXd& edge_cost,
                              const Eigen::VectorXd& transition_cost, EdgeIndex d,
                              std::vector<std::uint32_t> needed, bool with_counts) {
    for (auto e : m_settled) m_position[e] = kNone;
    m_settled.clear();
    m_counts.clear();
    std::sort(needed.begin(), needed.end());
    needed.erase(std::unique(needed.begin(), needed.end()), needed.end());
    std::size_t open = needed.empty() ? std::numeric_limits<std::size_t>::max() : needed.size();
    const auto cost = [&](std::uint32_t t, std::uint32_t a) {
        return transition_cost[t] + edge_cost[a];
    };
    const auto k = static_cast<Eigen::Index>(f.size());
    m_search.start_at(d);
    m_search.run(
        cost, [](std::uint32_t) { return 0.0; },
        [&](EdgeIndex e, double) {
            m_position[e.value()] = static_cast<std::uint32_t>(m_settled.size());
            m_settled.push_back(e.value());
            if (with_counts) {
                // F(e) = features of the move e -> next plus F(next); next is settled already
                const auto next = m_search.parent(e);
                Eigen::VectorXd c = Eigen::VectorXd::Zero(k);
                if (next.valid()) {
                    c = m_counts[m_position[next.value()]];
                    const auto t = m_graph.find_transition(e, next);
                    for (std::size_t j = 0; j < f.edge_columns.size(); ++j)
                        c[f.edge_columns[j]] += f.edge(next.value(), static_cast<Eigen::Index>(j));
                    for (std::size_t j = 0; j < f.transition_columns.size(); ++j)
                        c[f.transition_columns[j]] +=
                            f.transition(t->value(), static_cast<Eigen::Index>(j));
                }
                m_counts.push_back(std::move(c));
            }
            if (std::binary_search(needed.begin(), needed.end(), e.value())) --open;
            return open == 0 ? EdgeSearch::Next::stop : EdgeSearch::Next::expand;
        });
}

Eigen::VectorXd mean_features(const graph::RoadGraph& graph, const graph::FeatureMatrices& features,
                              const std::vector<std::vector<EdgeIndex>>& routes,
                              const std::vector<maxent::Trip>& trips) {
    Eigen::VectorXd sum = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(features.size()));
    for (std::size_t i = 0; i < trips.size(); ++i)
        sum +=
            maxent::path_features(graph, features, routes[i].empty() ? trips[i].edges : routes[i]);
    return sum / static_cast<double>(std::max<std::size_t>(trips.size(), 1));
}

Eigen::VectorXd expert_features(const graph::RoadGraph& graph,
                                const graph::FeatureMatrices& features,
                                const std::vector<maxent::Trip>& trips) {
    Eigen::VectorXd sum = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(features.size()));
    for (const auto& t : trips) sum += maxent::path_features(graph, features, t.edges);
    return sum / static_cast<double>(std::max<std::size_t>(trips.size(), 1));
}

Eigen::VectorXd feature_scale(const Eigen::VectorXd& expert) {
    return (expert.array() > 0).select(expert, 1.0);
}

}  // namespace routepref::baselines
