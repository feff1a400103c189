#pragma once
// Exact sampling of trips from the MaxEnt route distribution of known weights: the
// destination's backward pass gives the policy P(k -> a) = exp(-c) Z(a, d) / Z(k, d), and
// a walk that follows it from the origin until it first reaches d draws a path with
// probability exactly exp(-cost) / Z(o, d).
#include <cstdint>
#include <vector>

#include "maxent/likelihood.hpp"

namespace routepref::maxent {

struct SampleOptions {
    std::size_t trips = 100;
    std::uint64_t seed = 1;
    // Origins and destinations are drawn uniformly from the largest strongly connected
    // component, at least this many metres apart (straight line, xy).
    double min_distance_m = 0;
    int threads = 0;
};

// Throws std::runtime_error if theta makes the passes diverge. Trip i depends only on
// (seed, i), so the result is the same for any thread count.
std::vector<Trip> sample_trips(const graph::RoadGraph& graph,
                               const graph::FeatureMatrices& features,
                               const Eigen::VectorXd& theta, const SampleOptions& options);

}  // namespace routepref::maxent
