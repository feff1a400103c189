#include "maxent/sampler.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

#include "graph/shortest_path.hpp"

namespace routepref::maxent {

std::vector<graph::EdgeIndex> sample_path(const graph::RoadGraph& graph, const PathSums& sums,
                                          const LongBlock& to_destination, std::size_t column,
                                          graph::EdgeIndex origin, graph::EdgeIndex destination,
                                          std::mt19937_64& rng, std::size_t max_edges) {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const auto first_out = graph.first_out();
    const auto targets = graph.transition_targets();
    const auto& m = sums.move_weights();
    std::vector<graph::EdgeIndex> path = {origin};
    for (std::uint32_t e = origin.value(); e != destination.value();) {
        // inverse CDF over the outgoing moves (their weights sum to z(e)); the last move with
        // mass takes the rest
        long double total = 0;
        for (auto t = first_out[e]; t < first_out[e + 1]; ++t)
            total += m[t] * to_destination(targets[t], column);
        if (!(total > 0)) return {};
        long double r = static_cast<long double>(u(rng)) * total;
        std::uint32_t next = e;
        for (auto t = first_out[e]; t < first_out[e + 1]; ++t) {
            const long double w = m[t] * to_destination(targets[t], column);
            if (w <= 0) continue;
            next = targets[t];
            if ((r -= w) < 0) break;
        }
        if (path.size() >= max_edges) return {};
        e = next;
        path.push_back(graph::EdgeIndex(e));
    }
    return path;
}

std::vector<Trip> sample_trips(const graph::RoadGraph& graph,
                               const graph::FeatureMatrices& features, const Eigen::VectorXd& theta,
                               const SampleOptions& options) {
    Eigen::VectorXd edge_cost, transition_cost;
    graph::costs(features, theta, edge_cost, transition_cost);
    if ((edge_cost.array() < 0).any() || (transition_cost.array() < 0).any())
        throw std::invalid_argument("the profile gives negative costs");
    const PathSums sums(graph, edge_cost, transition_cost);
    if (!sums.convergent())
        throw std::runtime_error("sampling diverged: the weights make cycles too cheap");
    const auto components = graph::strong_components(graph);
    std::vector<std::uint32_t> pool;
    for (std::uint32_t e = 0; e < graph.num_edges(); ++e)
        if (components.component[e] == 0) pool.push_back(e);
    if (pool.size() < 2) throw std::runtime_error("the network has no two connected edges");

    // Trips in blocks of 8 destinations: one solve gives all their path sums.
    constexpr std::size_t kBlock = 8;
    std::vector<Trip> trips(options.trips);
    std::vector<char> failed(options.trips, 0);
    const std::size_t n_blocks = (options.trips + kBlock - 1) / kBlock;
    const int threads = options.threads > 0 ? options.threads : omp_get_max_threads();
#pragma omp parallel num_threads(threads)
    {
        BasicBlock<Extended> wide;
        LongBlock z;
#pragma omp for schedule(dynamic, 1)
        for (std::size_t b = 0; b < n_blocks; ++b) {
            const std::size_t first = b * kBlock, last = std::min(options.trips, first + kBlock);
            std::vector<std::mt19937_64> rngs;
            std::vector<std::pair<std::uint32_t, std::uint32_t>> od;
            for (std::size_t i = first; i < last; ++i) {
                std::seed_seq seq{static_cast<std::uint32_t>(options.seed),
                                  static_cast<std::uint32_t>(options.seed >> 32),
                                  static_cast<std::uint32_t>(i),
                                  static_cast<std::uint32_t>(i >> 32)};
                std::mt19937_64& rng = rngs.emplace_back(seq);
                std::uniform_int_distribution<std::size_t> pick(0, pool.size() - 1);
                std::uint32_t o = 0, d = 0;
                for (int attempt = 0;; ++attempt) {
                    o = pool[pick(rng)], d = pool[pick(rng)];
                    const auto a = graph.shape_xy(graph::EdgeIndex(o)).front();
                    const auto e = graph.shape_xy(graph::EdgeIndex(d)).back();
                    const double dist = std::hypot(a.x - e.x, a.y - e.y);
                    if (o != d &&
                        ((dist >= options.min_distance_m &&
                          (options.max_distance_m <= 0 || dist <= options.max_distance_m)) ||
                         attempt > 1000))
                        break;
                }
                od.emplace_back(o, d);
            }
            // solved in Extended values (several times faster than x87's long doubles, and on
            // the factors in doubles where they are complete), walked in long double
            wide.reset(graph.num_edges(), last - first);
            for (std::size_t c = 0; c < od.size(); ++c) wide(od[c].second, c) = Extended(1);
            sums.solve(wide);
            z.reset(graph.num_edges(), last - first);
            for (std::size_t e = 0; e < z.rows(); ++e)
                for (std::size_t c = 0; c < z.width(); ++c)
                    z(e, c) = std::ldexp(
                        static_cast<long double>(wide(e, c).m),
                        static_cast<int>(std::clamp<std::int64_t>(wide(e, c).e, -20000, 20000)));
            for (std::size_t i = first; i < last; ++i) {
                const std::size_t c = i - first;
                const auto [o, d] = od[c];
                for (int attempt = 0; attempt < (options.loop_free ? 1000 : 1); ++attempt) {
                    trips[i].edges =
                        sample_path(graph, sums, z, c, graph::EdgeIndex(o), graph::EdgeIndex(d),
                                    rngs[c], 100 * graph.num_edges());
                    auto sorted = trips[i].edges;
                    std::sort(sorted.begin(), sorted.end());
                    if (std::adjacent_find(sorted.begin(), sorted.end()) == sorted.end()) break;
                }
                failed[i] = trips[i].edges.empty();
            }
        }
    }
    for (char f : failed)
        if (f) throw std::runtime_error("sampling failed: a drawn path did not arrive");
    return trips;
}

}  // namespace routepref::maxent
