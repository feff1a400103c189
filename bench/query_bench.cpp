// Query latency of the predictors on one network (Google Benchmark): the most likely route
// (A*) and the destination posterior after the first half of that route, over random queries
// on the network's largest strongly connected component. Each repetition is one query, so the
// aggregates p50 and p99 are per-query latencies; the queries are drawn and their routes
// found once before timing.
// Usage: query_bench NET [benchmark flags]   (e.g. --benchmark_format=json)
#include <benchmark/benchmark.h>

#include <algorithm>
#include <iostream>
#include <memory>
#include <random>

#include "graph/shortest_path.hpp"
#include "importers/network.hpp"
#include "maxent/move_cost.hpp"
#include "predict/destination.hpp"
#include "predict/route_model.hpp"

using namespace routepref;

namespace {

constexpr int kQueries = 1000;

struct Query {
    graph::EdgeIndex from, to;
    std::vector<graph::EdgeIndex> partial;  // the first half of the most likely route
};

struct Setup {
    graph::RoadGraph graph;
    graph::FeatureMatrices features;
    std::unique_ptr<predict::RouteModel> model;
    std::unique_ptr<predict::DestinationPredictor> destinations;
    std::vector<Query> queries;
    std::size_t next = 0;
    const Query& query() { return queries[next++ % queries.size()]; }
};

std::string g_net;

Setup& setup() {
    static Setup s = [] {
        Setup s;
        importers::Diagnostics diag;
        s.graph = importers::load_network(g_net, {"passenger"}, diag);
        const auto& g = s.graph;
        const std::vector<std::string> names = {"travel_time", "traffic_light", "class_residential",
                                                "turn_left",   "turn_right",    "turn_uturn"};
        s.features = maxent::model_features(g, names, maxent::convergent_move_cost(g));
        s.model = std::make_unique<predict::RouteModel>(
            g, s.features, (Eigen::VectorXd(6) << 0.1, 1.0, 0.8, 1.2, 0.4, 3.0).finished());
        s.destinations = std::make_unique<predict::DestinationPredictor>(
            g, s.model->path_sums(),
            predict::DestinationPrior::from_counts(std::vector<double>(g.num_edges(), 0.0)));
        const auto comp = graph::strong_components(g);
        std::vector<std::uint32_t> pool;
        for (std::uint32_t e = 0; e < g.num_edges(); ++e)
            if (comp.component[e] == 0) pool.push_back(e);
        std::mt19937 rng(1);
        while (s.queries.size() < kQueries) {
            const graph::EdgeIndex o(pool[rng() % pool.size()]), d(pool[rng() % pool.size()]);
            const auto path = s.model->most_likely(o, d);
            if (!path) continue;
            s.queries.push_back(
                {o,
                 d,
                 {path->edges.begin(),
                  path->edges.begin() + std::max<std::size_t>(1, path->edges.size() / 2)}});
        }
        return s;
    }();
    return s;
}

void Route(benchmark::State& state) {
    auto& s = setup();
    for (auto _ : state) {
        const auto& q = s.query();
        benchmark::DoNotOptimize(s.model->most_likely(q.from, q.to));
    }
    state.counters["edges"] = static_cast<double>(s.graph.num_edges());
}

void Destination(benchmark::State& state) {
    auto& s = setup();
    for (auto _ : state) {
        const auto& q = s.query();
        const auto p = s.destinations->posterior(q.partial);
        benchmark::DoNotOptimize(predict::DestinationPredictor::top_k(p, 5));
    }
}

double percentile(const std::vector<double>& v, double q) {
    auto sorted = v;
    std::sort(sorted.begin(), sorted.end());
    return sorted[static_cast<std::size_t>(q * static_cast<double>(sorted.size() - 1))];
}

void per_query(benchmark::internal::Benchmark* b) {
    b->Iterations(1)
        ->Repetitions(kQueries)
        ->ComputeStatistics("p50", [](const std::vector<double>& v) { return percentile(v, 0.5); })
        ->ComputeStatistics("p99", [](const std::vector<double>& v) { return percentile(v, 0.99); })
        ->ReportAggregatesOnly(true)
        ->Unit(benchmark::kMillisecond);
}

}  // namespace

BENCHMARK(Route)->Apply(per_query);
BENCHMARK(Destination)->Apply(per_query);

int main(int argc, char** argv) {
    benchmark::Initialize(&argc, argv);
    if (argc != 2) {
        std::cerr << "usage: query_bench NET [--benchmark_* flags]\n";
        return 2;
    }
    g_net = argv[1];
    setup();  // load and draw the queries before anything is timed
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
}
