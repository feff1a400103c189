#pragma once
// Maximum margin planning (Ratliff, Bagnell & Zinkevich 2006): weights under which each
// demonstrated route is cheaper than every other route by at least its loss,
//   min over w >= 0 of  (1/N) sum_i [ w.f(z_i) - min_z ( w.f(z) - L_i(z) ) ] + (lambda/2) |w|^2,
// on counts scaled as in apprenticeship.hpp. The loss L_i(z) is the share of demonstrated
// route i's length (after its first edge) that z leaves out, times `margin`: 1 - the distance
// match the evaluation reports. Loss-augmented planning then stays a shortest-path search with
// costs >= 0: min_z w.f(z) - L_i(z) = min_z [w.f(z) + margin * covered length / length] - margin,
// i.e. each edge of route i costs margin * its share of the length more. The hinge is
// minimised by projected subgradient steps of size eta0 / sqrt(t) (the first of length `step`
// times the start's |w|); the best iterate is kept.
// Each trip's loss-augmented search starts at its origin (its extra costs are its own).
#include <Eigen/Core>
#include <iosfwd>
#include <vector>

#include "graph/features.hpp"
#include "graph/road_graph.hpp"
#include "maxent/likelihood.hpp"

namespace routepref::baselines {

struct MmpOptions {
    double lambda = 1e-3;
    double margin = 1;
    int iterations = 100;
    double step = 4;  // the first step's length, relative to the start's |w|
    int threads = 0;
    std::ostream* progress = nullptr;
};
struct MmpResult {
    Eigen::VectorXd theta;          // per feature
    std::vector<double> objective;  // per iteration
    double hinge = 0;               // (1/N) sum of the hinge terms at theta
};
MmpResult max_margin_planning(const graph::RoadGraph& graph, const graph::FeatureMatrices& features,
                              const std::vector<maxent::Trip>& trips, const MmpOptions& options);

// Per trip, the hinge w.f(z_i) - min_z (w.f(z) - L_i(z)) >= 0 at weights theta (unscaled), and
// the loss-augmented route (loss and margin as above).
struct Hinge {
    double value = 0;
    std::vector<graph::EdgeIndex> route;
};
std::vector<Hinge> mmp_hinges(const graph::RoadGraph& graph, const graph::FeatureMatrices& features,
                              const Eigen::VectorXd& theta, const std::vector<maxent::Trip>& trips,
                              double margin, int threads);
// The same under any costs >= 0 per edge entered and per transition taken (LEARCH's).
std::vector<Hinge> loss_augmented_hinges(const graph::RoadGraph& graph,
                                         const graph::RouteCosts& costs,
                                         const std::vector<maxent::Trip>& trips, double margin,
                                         int threads);
// L_i(z): margin times the share of trip's length after its first edge that z does not use.
double route_loss(const graph::RoadGraph& graph, const std::vector<graph::EdgeIndex>& trip,
                  const std::vector<graph::EdgeIndex>& route, double margin);

}  // namespace routepref::baselines
