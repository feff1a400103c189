#pragma once
// MaxEnt IRL (Ziebart et al. 2008) on the edge-based road graph: the log-likelihood of trips
// and its gradient.
//
// Model. A trip is an edge sequence e0..eT from its origin e0 to its destination eT. Taking
// the move k -> a costs c(k,a) = theta . g(k,a) + theta . f(a) + kappa (transition
// features, the features of the edge entered, and the features' fixed move cost, see
// move_cost.hpp). P(trip | e0, eT) = exp(-sum of move costs) / Z(e0, eT)
// where Z sums over all paths from e0 that end the first time they reach eT (the
// destination absorbs). The origin edge's own features are the same for every path and are
// not charged. NLL = sum over trips of [cost(trip) + log Z(e0, eT)]; its gradient is the
// observed minus the expected feature counts.
//
// All of it comes from one sparse LU of I - M per evaluation (maxent/path_sums.hpp): for
// destinations with short enough trips, solves restricted to what each trip's two edges reach
// in the factors and one reverse pass of the factorisation for many destinations at once
// (docs/model.md); for the others two triangular solves per destination; exact for every trip
// whatever its -log Z, with no per-destination pass over the graph and no iteration. The same
// factorisation tests convergence: where the weights make cycles too cheap (spectral radius of M >=
// 1) a pivot is not positive and the evaluation reports divergence at the cost of that one
// factorisation. Only edges that lie between some origin and some destination take part: a cheap
// loop in a corner no trip can reach and leave (a clipped extract's exits) does not count.
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "graph/features.hpp"
#include "graph/road_graph.hpp"
#include "maxent/path_sums.hpp"

namespace routepref::maxent {

struct Trip {
    std::vector<graph::EdgeIndex> edges;  // origin first, destination last
};

// What a likelihood keeps of a trip: its two ends, its moves and its feature counts. A
// distributed run reads and summarises only its share of the trips and gathers the others'
// summaries (pipeline/trip_log.hpp): the same summaries in the same order, the same likelihood.
struct TripSummary {
    std::uint32_t origin = 0, destination = 0;
    std::size_t moves = 0;   // edges after the origin; 0: a trip that never leaves, no information
    Eigen::VectorXd counts;  // path_features of the trip
};
// The summary of a trip, checked: its edges exist, consecutive ones are transitions, and the
// destination does not come before the end. Throws std::invalid_argument saying what is wrong
// (the caller names the trip).
TripSummary summarise(const graph::RoadGraph& graph, const graph::FeatureMatrices& features,
                      std::span<const graph::EdgeIndex> edges);
// Each trip's, in order; the error names the trip by its index.
std::vector<TripSummary> summarise(const graph::RoadGraph& graph,
                                   const graph::FeatureMatrices& features,
                                   const std::vector<Trip>& trips);

struct Evaluation {
    double nll = 0;            // sum over trips; +inf when diverged
    Eigen::VectorXd gradient;  // d nll / d theta
    bool diverged = false;     // spectral radius of M >= 1: Z is infinite
    // Blocks whose sums overflowed even in Extended values (only next to the edge of the
    // convergent region, where G itself is huge); the evaluation then reports +inf as well,
    // never a wrong number.
    std::size_t out_of_range = 0;
    std::size_t extended_blocks = 0;  // blocks with destinations solved in Extended (long trips)
    std::size_t trips = 0;
    std::size_t factor_nonzeros = 0;  // nonzeros of the L and U factors of I - M
    std::size_t solve_blocks = 0;     // blocks of right-hand sides solved with them
};

// The likelihood of a fixed set of trips on a fixed graph and feature set. Trips are
// validated once (summarise): std::invalid_argument names the bad trip.
class Likelihood {
  public:
    Likelihood(const graph::RoadGraph& graph, const graph::FeatureMatrices& features,
               const std::vector<Trip>& trips);
    // The graph and the features are kept by reference: temporaries would dangle.
    Likelihood(const graph::RoadGraph& graph, graph::FeatureMatrices&& features,
               const std::vector<Trip>& trips) = delete;
    // One likelihood per set of summarised trips, in order; sets on the same active edges
    // share one factor pattern. With a `team`, its processes make the patterns at once, one
    // each (FactorPattern::made_by); on `threads` (<= 0: all cores) each pattern's two
    // orderings at once: the same likelihoods.
    static std::vector<Likelihood> several(
        const graph::RoadGraph& graph, const graph::FeatureMatrices& features,
        std::span<const std::vector<TripSummary>* const> trip_sets, const Team* team = nullptr,
        int threads = 1);

    // Negative log-likelihood and gradient at theta; threads <= 0 means all cores. The result
    // is bit-for-bit the same for any thread count.
    Evaluation evaluate(const Eigen::VectorXd& theta, int threads = 0) const;

    // Destinations are solved in fixed blocks of 8, in destination order: the unit of work
    // that evaluate() spreads over threads and a distributed run over processes. Each
    // block's terms are summed in block order, so the sum is the same wherever they came from.
    struct BlockTerms {
        bool in_range = true;   // false: the block's sums overflowed
        bool extended = false;  // with destinations solved in Extended
        double nll = 0;
        Eigen::VectorXd gradient;
        double seconds = 0;  // how long it took (to share the next evaluation's work out by)
    };
    struct Partial {
        bool diverged = false;  // then `blocks` is empty
        std::size_t factor_nonzeros = 0;
        std::vector<std::pair<std::size_t, BlockTerms>> blocks;  // (block, its terms)
        std::vector<std::pair<std::size_t, BlockTerms>> lanes;   // (lane, its terms)
        // The lanes' expected feature counts, from one reverse pass of all their seeds (their
        // terms hold the observed ones): in the call that solved the lanes, or in every
        // process's; empty where no destination is joint.
        Eigen::VectorXd joint_expected;
    };
    std::size_t num_blocks() const;
    // Destinations with short enough trips are not solved in their blocks but jointly, in
    // kLanes fixed shares ("lanes", likelihood.cpp): each lane's solves are one unit of work as
    // a block is, summed after the blocks in lane order, and the seeds of all lanes, summed in
    // lane order, go through one reverse pass of the factorisation (their expected counts).
    static constexpr std::size_t kLanes = 2;
    // Where block_terms takes its blocks from: the next block to solve, or none once all are
    // taken. Called by one thread at a time, until it first gives none. The processes of a
    // distributed evaluation take from one queue (mpi/distributed.hpp), so that a faster
    // process takes more blocks.
    using NextBlock = std::function<std::optional<std::size_t>()>;
    // The terms of the given lanes and of the blocks `next` gives at theta: one factorisation
    // (with a `team`, made in shares by its processes, see PathSums), then the lanes and the
    // blocks over `threads` threads (<= 0: all cores), each thread taking its next block as
    // it finishes one, then the lanes' reverse pass. `lanes`: alone, every lane (0 to
    // kLanes - 1) or none; with a team of several, each process the lanes l with l mod its
    // size equal to its rank (the pass needs all lanes' seeds; throws otherwise).
    Partial block_terms(const Eigen::VectorXd& theta, const NextBlock& next,
                        std::span<const std::size_t> lanes, int threads = 0,
                        const Team* team = nullptr) const;
    // evaluate()'s result from the terms of every block and lane (in any order; summed in
    // block order, then lane order, then the lanes' expected counts).
    Evaluation sum_blocks(const Partial& all) const;

    std::size_t num_destinations() const { return m_destinations.size(); }
    // The ordering and fill pattern its evaluations factorise with (see m_pattern).
    const FactorPattern& factor_pattern() const { return *m_pattern; }
    std::size_t num_trips() const { return m_num_trips; }
    // Observed feature counts summed over all trips (ordered as features.names).
    const Eigen::VectorXd& observed_total() const { return m_observed_total; }

  private:
    template <typename Scalar>
    struct BlockSolver;
    struct Unpatterned {};
    // Everything but the pattern.
    Likelihood(const graph::RoadGraph& graph, const graph::FeatureMatrices& features,
               const std::vector<TripSummary>& trips, Unpatterned);
    // The edges between some trip's origin and some trip's destination, one flag each.
    std::vector<char> active_edges() const;
    struct Destination {
        std::uint32_t edge;
        std::vector<std::pair<std::uint32_t, double>> origins;  // (origin, trips)
        Eigen::VectorXd observed;  // summed feature counts of its trips
        double moves = 0;          // summed moves of its trips (each pays the move cost)
        std::size_t trips = 0;
        // Each trip's feature counts and moves: the dearest trip's cost bounds Z from below
        // (block_terms picks the scalar type with it).
        std::vector<Eigen::VectorXd> trip_counts;
        std::vector<double> trip_moves;
    };
    const graph::RoadGraph& m_graph;
    const graph::FeatureMatrices& m_features;
    std::vector<Destination> m_destinations;
    Eigen::VectorXd m_observed_total;
    std::size_t m_num_trips = 0;
    // The ordering and fill pattern of I - M, made once (an evaluation then only factorises
    // numerically), on the active edges: those reachable from some trip's origin that can
    // reach some trip's destination. Every path of every trip's Z stays in them (see
    // PathSums' `active`).
    std::shared_ptr<const FactorPattern> m_pattern;
};

// Where a likelihood's evaluations run: empty for likelihood.evaluate(theta, threads) in this
// process; a distributed run (mpi/) spreads the blocks over processes.
using Evaluator = std::function<Evaluation(const Likelihood& likelihood,
                                           const Eigen::VectorXd& theta, int threads)>;

// Feature counts of one path (edge features of every edge after the first, transition
// features of every move). Throws std::invalid_argument if a move is not a transition.
Eigen::VectorXd path_features(const graph::RoadGraph& graph, const graph::FeatureMatrices& features,
                              std::span<const graph::EdgeIndex> edges);

}  // namespace routepref::maxent
