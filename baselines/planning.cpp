#include "baselines/planning.hpp"

#include <omp.h>

#include <algorithm>
#include <map>

#include "graph/edge_search.hpp"

namespace routepref::baselines {

using graph::EdgeIndex;
using graph::EdgeSearch;

std::vector<std::vector<EdgeIndex>> least_cost_routes(const graph::RoadGraph& graph,
                                                      const Eigen::VectorXd& edge_cost,
                                                      const Eigen::VectorXd& transition_cost,
                                                      const std::vector<maxent::Trip>& trips,
                                                      int threads) {
    // trips by destination, in destination order: each group is one search
    std::map<std::uint32_t, std::vector<std::size_t>> by_destination;
    for (std::size_t i = 0; i < trips.size(); ++i)
        if (!trips[i].edges.empty()) by_destination[trips[i].edges.back().value()].push_back(i);
    const std::vector<std::pair<std::uint32_t, std::vector<std::size_t>>> groups(
        by_destination.begin(), by_destination.end());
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
