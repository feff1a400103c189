#pragma once
// Exact sampling of trips from the MaxEnt route distribution of known weights: with
// z = Z(., d) (a column of G, path_sums.hpp), the policy P(k -> a) = m(k, a) z(a) / z(k) walked
// from the origin until it first reaches d draws a path with probability exactly
// exp(-cost) / Z(o, d).
#include <cstdint>
#include <random>
#include <vector>

#include "maxent/likelihood.hpp"
#include "maxent/path_sums.hpp"

namespace routepref::maxent {

struct SampleOptions {
    std::size_t trips = 100;
    std::uint64_t seed = 1;
    // Origins and destinations are drawn uniformly from the largest strongly connected
    // component, at least this many metres apart (straight line, xy), after 1000 tries any.
    double min_distance_m = 0;
    double max_distance_m = 0;  // and at most this many (0: no limit)
    // Draw again (up to 1000 times) while the path uses an edge twice: the MaxEnt distribution
    // conditioned on loop-free routes. Where loops are cheap (a mini-roundabout of 20 m has
    // almost no cost) exact draws circle them, which drivers do not.
    bool loop_free = false;
    int threads = 0;
};

// One path drawn from the policy towards `destination`, whose path sums to it are column
// `column` of `to_destination` (G e_d, any positive scale), from `origin` until the
// destination is reached; empty if it has not arrived after `max_edges` edges.
std::vector<graph::EdgeIndex> sample_path(const graph::RoadGraph& graph, const PathSums& sums,
                                          const LongBlock& to_destination, std::size_t column,
                                          graph::EdgeIndex origin, graph::EdgeIndex destination,
                                          std::mt19937_64& rng, std::size_t max_edges);

// Throws std::runtime_error if theta makes the passes diverge. Trip i depends only on
// (seed, i), so the result is the same for any thread count.
std::vector<Trip> sample_trips(const graph::RoadGraph& graph,
                               const graph::FeatureMatrices& features, const Eigen::VectorXd& theta,
                               const SampleOptions& options);

}  // namespace routepref::maxent
