// Query latency of the predictors: most likely route (A*) and destination posterior, over
// random queries on a network's largest strongly connected component; p50 and p99.
// Usage: query_bench NET [queries]  -> JSON on stdout
#include <algorithm>
#include <chrono>
#include <iostream>
#include <nlohmann/json.hpp>
#include <random>

#include "graph/shortest_path.hpp"
#include "importers/network.hpp"
#include "maxent/move_cost.hpp"
#include "predict/destination.hpp"
#include "predict/route_model.hpp"

using namespace routepref;

int main(int argc, char** argv) {
    if (argc < 2) {
        std::cerr << "usage: query_bench NET [queries]\n";
        return 2;
    }
    const int queries = argc > 2 ? std::atoi(argv[2]) : 1000;
    importers::Diagnostics diag;
    const auto g = importers::load_network(argv[1], {"passenger"}, diag);
    const auto comp = graph::strong_components(g);
    std::vector<std::uint32_t> pool;
    for (std::uint32_t e = 0; e < g.num_edges(); ++e)
        if (comp.component[e] == 0) pool.push_back(e);
    const std::vector<std::string> names = {"travel_time", "traffic_light", "class_residential",
                                            "turn_left",   "turn_right",    "turn_uturn"};
    const auto f = maxent::model_features(g, names, maxent::convergent_move_cost(g));
    const predict::RouteModel model(
        g, f, (Eigen::VectorXd(6) << 0.1, 1.0, 0.8, 1.2, 0.4, 3.0).finished());
    predict::DestinationPredictor dest(
        g, model.path_sums(), predict::DestinationPrior::from_counts(std::vector<double>(g.num_edges(), 0.0)));
    std::mt19937 rng(1);
    using Clock = std::chrono::steady_clock;
    std::vector<double> route_ms, dest_ms;
    std::size_t route_edges = 0;
    for (int q = 0; q < queries; ++q) {
        const graph::EdgeIndex o(pool[rng() % pool.size()]), d(pool[rng() % pool.size()]);
        auto t0 = Clock::now();
        const auto path = model.most_likely(o, d);
        route_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
        if (!path) continue;
        route_edges += path->edges.size();
        // a partial trip: the first half of that route
        std::vector<graph::EdgeIndex> partial(
            path->edges.begin(),
            path->edges.begin() + std::max<std::size_t>(1, path->edges.size() / 2));
        t0 = Clock::now();
        const auto p = dest.posterior(partial);
        const auto top = predict::DestinationPredictor::top_k(p, 5);
        dest_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
        if (top.empty()) return 1;
    }
    auto pct = [](std::vector<double> v, double q) {
        std::sort(v.begin(), v.end());
        return v[static_cast<std::size_t>(q * (v.size() - 1))];
    };
    std::cout << nlohmann::json{{"net", argv[1]},
                                {"edges", g.num_edges()},
                                {"queries", queries},
                                {"mean_route_edges", static_cast<double>(route_edges) / queries},
                                {"route_p50_ms", pct(route_ms, 0.5)},
                                {"route_p99_ms", pct(route_ms, 0.99)},
                                {"destination_p50_ms", pct(dest_ms, 0.5)},
                                {"destination_p99_ms", pct(dest_ms, 0.99)}}
                     .dump()
              << "\n";
}
