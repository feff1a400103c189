#include "maxent/likelihood.hpp"

#include <omp.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>

#include "maxent/path_sums.hpp"

namespace routepref::maxent {

Eigen::VectorXd path_features(const graph::RoadGraph& graph, const graph::FeatureMatrices& f,
                              std::span<const graph::EdgeIndex> edges) {
    Eigen::VectorXd counts = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(f.size()));
    for (std::size_t i = 1; i < edges.size(); ++i) {
        const auto t = graph.find_transition(edges[i - 1], edges[i]);
        if (!t)
            throw std::invalid_argument("no transition from edge '" + graph.edge_id(edges[i - 1]) +
                                        "' to '" + graph.edge_id(edges[i]) + "'");
        for (std::size_t c = 0; c < f.edge_columns.size(); ++c)
            counts[f.edge_columns[c]] += f.edge(edges[i].value(), static_cast<Eigen::Index>(c));
        for (std::size_t c = 0; c < f.transition_columns.size(); ++c)
            counts[f.transition_columns[c]] +=
                f.transition(t->value(), static_cast<Eigen::Index>(c));
    }
    return counts;
}

TripSummary summarise(const graph::RoadGraph& graph, const graph::FeatureMatrices& features,
                      std::span<const graph::EdgeIndex> edges) {
    if (edges.empty()) throw std::invalid_argument("no edges");
    for (auto e : edges)
        if (e.value() >= graph.num_edges()) throw std::invalid_argument("edge index out of range");
    TripSummary out;
    out.origin = edges.front().value();
    out.destination = edges.back().value();
    if (edges.size() < 2) return out;  // origin == destination: probability 1, no information
    if (std::find(edges.begin(), edges.end() - 1, edges.back()) != edges.end() - 1)
        throw std::invalid_argument("passes its destination before the end");
    out.moves = edges.size() - 1;
    out.counts = path_features(graph, features, edges);
    return out;
}

std::vector<TripSummary> summarise(const graph::RoadGraph& graph,
                                   const graph::FeatureMatrices& features,
                                   const std::vector<Trip>& trips) {
    std::vector<TripSummary> out;
    out.reserve(trips.size());
    for (std::size_t i = 0; i < trips.size(); ++i) {
        try {
            out.push_back(summarise(graph, features, trips[i].edges));
        } catch (const std::invalid_argument& e) {
            throw std::invalid_argument("trip " + std::to_string(i) + ": " + e.what());
        }
    }
    return out;
}

Likelihood::Likelihood(const graph::RoadGraph& graph, const graph::FeatureMatrices& features,
                       const std::vector<Trip>& trips)
    : Likelihood(graph, features, summarise(graph, features, trips), Unpatterned{}) {
    const auto active = active_edges();
    m_pattern = std::make_shared<const FactorPattern>(graph, &active);
}

std::vector<Likelihood> Likelihood::several(
    const graph::RoadGraph& graph, const graph::FeatureMatrices& features,
    std::span<const std::vector<TripSummary>* const> trip_sets, const Team* team, int threads) {
    if (threads <= 0) threads = omp_get_max_threads();
    std::vector<Likelihood> out;
    // Sets on the same active edges share one pattern: on a strongly connected network (the
    // 274 x 274 grid, the Porto trips sampled from a profile) the training and the validation
    // trips have the same, and making it twice cost one process 5.5 of its 97 s.
    std::vector<std::vector<char>> active;  // each distinct set once
    std::vector<std::size_t> pattern_of;    // per trip set: its entry in `active`
    for (const auto* trips : trip_sets) {
        out.push_back(Likelihood(graph, features, *trips, Unpatterned{}));
        auto edges = out.back().active_edges();
        const auto same = std::find(active.begin(), active.end(), edges);
        pattern_of.push_back(static_cast<std::size_t>(same - active.begin()));
        if (same == active.end()) active.push_back(std::move(edges));
    }
    std::vector<std::shared_ptr<const FactorPattern>> patterns;
    if (team) {
        patterns = FactorPattern::made_by(*team, graph, active,
                                          FactorPattern::Ordering::fewest_entries, threads);
    } else {
        for (const auto& edges : active)
            patterns.push_back(std::make_shared<const FactorPattern>(
                graph, &edges, FactorPattern::Ordering::fewest_entries, threads));
    }
    for (std::size_t i = 0; i < out.size(); ++i) out[i].m_pattern = patterns[pattern_of[i]];
    return out;
}

Likelihood::Likelihood(const graph::RoadGraph& graph, const graph::FeatureMatrices& features,
                       const std::vector<TripSummary>& trips, Unpatterned)
    : m_graph(graph), m_features(features) {
    const auto k = static_cast<Eigen::Index>(features.size());
    m_observed_total = Eigen::VectorXd::Zero(k);
    std::map<std::uint32_t, Destination> by_destination;  // ordered: deterministic sums
    for (const auto& trip : trips) {
        if (trip.moves == 0) continue;
        if (trip.counts.size() != k || trip.destination >= graph.num_edges() ||
            trip.origin >= graph.num_edges())
            throw std::invalid_argument("a trip summary of another graph or feature set");
        auto& dest = by_destination[trip.destination];
        if (dest.trips == 0) dest.edge = trip.destination, dest.observed = Eigen::VectorXd::Zero(k);
        const auto moves = static_cast<double>(trip.moves);
        dest.observed += trip.counts;
        dest.moves += moves;
        dest.trip_counts.push_back(trip.counts);
        dest.trip_moves.push_back(moves);
        m_observed_total += trip.counts;
        ++dest.trips;
        ++m_num_trips;
        auto it = std::find_if(dest.origins.begin(), dest.origins.end(),
                               [&](const auto& o) { return o.first == trip.origin; });
        if (it == dest.origins.end())
            dest.origins.emplace_back(trip.origin, 1.0);
        else
            it->second += 1;
    }
    for (auto& [d, dest] : by_destination) m_destinations.push_back(std::move(dest));
}

std::vector<char> Likelihood::active_edges() const {
    const auto& graph = m_graph;
    // forward search from every origin, backward from every destination
    const std::size_t n = graph.num_edges();
    std::vector<char> from_origin(n, 0), to_destination(n, 0);
    auto search = [&](std::vector<char>& seen, std::vector<std::uint32_t> stack, bool forward) {
        for (auto e : stack) seen[e] = 1;
        while (!stack.empty()) {
            const auto e = stack.back();
            stack.pop_back();
            const auto first = forward ? graph.first_out() : graph.first_in();
            for (auto i = first[e]; i < first[e + 1]; ++i) {
                const auto next = forward ? graph.transition_targets()[i]
                                          : graph.transition_sources()[graph.in_transitions()[i]];
                if (!seen[next]) seen[next] = 1, stack.push_back(next);
            }
        }
    };
    std::vector<std::uint32_t> origins, destinations;
    for (const auto& dest : m_destinations) {
        destinations.push_back(dest.edge);
        for (const auto& [o, count] : dest.origins) origins.push_back(o);
    }
    search(from_origin, origins, true);
    search(to_destination, destinations, false);
    std::vector<char> active(n);
    for (std::size_t e = 0; e < n; ++e) active[e] = from_origin[e] && to_destination[e];
    return active;
}

namespace {

// With G = (I - M)^-1 (path_sums.hpp), the destination-absorbing partition function is
//   z^d = G e_d / G_dd                                   (first-passage decomposition)
// and the forward pass y = (I - M_d)^-T r, r = p0 / z^d, follows from Sherman-Morrison
// (M_d drops d's outgoing moves, and z^d . r = N_d):
//   y = G^T (r - N_d e_d) + N_d e_d,  N_d = trips to d,
// so each destination costs one solve with G and one with G^T, on the same factors.
// Expected move counts are n(k,a) = y_k m(k,a) z_a for k != d. Destinations are solved in
// fixed blocks of kBlock right-hand sides and the blocks' sums added in block order, so the
// arithmetic does not depend on the thread count.
//
// Precision. A destination is solved in doubles, for s z with s = 2^797 (about 1e240): the
// right-hand side is s e_d and the forward one p0 / (s z) - (N_d / s) e_d, so n(k, a) and the
// NLL are unchanged. Values of s z below 1e-308 are then lost, which is harmless while every
// origin's s z is above kSafeZ (z_o above about 1e-490): a lost s z_a could only matter in
// n(k,a) = y_k m z_a if y_k exceeded 1e308 relative to 1/(s z_o). (With s, a factor entry
// lost to underflow would no longer be negligible, so s = 1 unless the double copy of the
// factors is complete.) Where an origin's Z is smaller (long or costly trips) the destination
// is solved in Extended values (extended.hpp) with s = 1, exact at any trip length. Which it
// needs is known before solving: Z(o, d) >= exp(-cost of the trip observed from o), so a
// destination whose trips all cost less than double_cost (1100 with the shift) is safe in
// doubles; doubles that fail anyway (an overflow near the edge of the convergent region) send
// their destinations to Extended as well.
constexpr std::size_t kBlock = 8;
constexpr double kSafeZ = 1e-250;
constexpr double kDoubleShift = 0x1p797;

double log_of(double x) { return std::log(x); }
double log_of(Extended x) { return log(x); }
bool finite(double x) { return std::isfinite(x); }
bool finite(Extended x) { return isfinite(x); }
// z <- z f without normalising (one product per value; mantissas stay in [0.25, 1)).
void scale(double& z, double f) { z *= f; }
void scale(Extended& z, Extended f) { z.m *= f.m, z.e += f.e; }

// Feature counts from expected move counts: edge features by the expected entries of each
// edge, then both as products with the feature matrices (one pass over each, and no sum
// waiting on the one before). `entries` is a buffer.
Eigen::VectorXd expected_counts(const graph::RoadGraph& graph, const graph::FeatureMatrices& f,
                                const std::vector<double>& moves, Eigen::VectorXd& entries) {
    const auto targets = graph.transition_targets();
    const std::size_t nt = moves.size();
    Eigen::VectorXd expected = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(f.size()));
    entries.setZero(static_cast<Eigen::Index>(graph.num_edges()));
    for (std::size_t t = 0; t < nt; ++t) entries[targets[t]] += moves[t];
    const Eigen::VectorXd by_edge = f.edge.transpose() * entries;
    const Eigen::VectorXd by_transition =
        f.transition.transpose() *
        Eigen::Map<const Eigen::VectorXd>(moves.data(), static_cast<Eigen::Index>(nt));
    for (std::size_t j = 0; j < f.edge_columns.size(); ++j)
        expected[f.edge_columns[j]] += by_edge[static_cast<Eigen::Index>(j)];
    for (std::size_t j = 0; j < f.transition_columns.size(); ++j)
        expected[f.transition_columns[j]] += by_transition[static_cast<Eigen::Index>(j)];
    return expected;
}

struct BlockResult {
    bool in_range = true;  // every origin's Z is above the scalar type's safe limit
    double nll = 0;
    Eigen::VectorXd counts;  // observed - expected feature counts of the block's trips
    // where not in range: the destinations (positions in the list solved) that are not; empty
    // where the cause is not one destination's (an overflow of the whole block)
    std::vector<std::size_t> out_of_range;
};

}  // namespace

template <typename S>
struct Likelihood::BlockSolver {
    const Likelihood& lik;
    const PathSums& sums;
    const Eigen::VectorXd& theta;
    std::span<const std::uint32_t> sources;
    BasicBlock<S> z, y;
    std::vector<double> moves;
    Eigen::VectorXd entries;  // expected entries per edge

    BlockSolver(const Likelihood& l, const PathSums& s, const Eigen::VectorXd& t)
        : lik(l),
          sums(s),
          theta(t),
          sources(l.m_graph.transition_sources()),
          moves(sources.size()) {}

    // Solves the destinations `dests` (indices into m_destinations) for `shift` z; in_range
    // false if S cannot represent them safely (an origin's shift z at or below safe_z), with
    // the destinations that cannot be in out_of_range.
    BlockResult run(std::span<const std::size_t> dests, S shift, S safe_z) {
        const std::size_t n = lik.m_graph.num_edges();
        const std::size_t cols = dests.size();
        BlockResult r;
        z.reset(n, cols);
        for (std::size_t c = 0; c < cols; ++c) z(lik.m_destinations[dests[c]].edge, c) = shift;
        sums.solve(z);
        const double log_shift = log_of(shift);
        y.reset(n, cols);
        for (std::size_t c = 0; c < cols; ++c) {
            const Destination& dest = lik.m_destinations[dests[c]];
            const S gdd = z(dest.edge, c) / shift;  // G_dd >= 1
            bool ok = gdd >= S(1) && finite(gdd);
            const S to_z = 1 / gdd;
            for (std::size_t e = 0; ok && e < n; ++e) scale(z(e, c), to_z);  // now shift * Z(e, d)
            for (const auto& [o, count] : dest.origins)
                ok = ok && z(o, c) > safe_z && finite(z(o, c));
            if (!ok) {
                r.in_range = false;
                r.out_of_range.push_back(c);
                continue;
            }
            if (!r.in_range) continue;  // only the destinations out of range are still wanted
            r.nll += theta.dot(dest.observed) + lik.m_features.move_cost * dest.moves;
            for (const auto& [o, count] : dest.origins) {
                const S zo = z(o, c);
                y(o, c) += static_cast<S>(count) / zo;
                r.nll += count * (log_of(zo) - log_shift);
            }
            y(dest.edge, c) -= static_cast<S>(dest.trips) / shift;
        }
        if (!r.in_range) return r;
        sums.solve_transposed(y);
        // y_d itself would be y_d + N_d, but no move leaves d: n(d, a) = 0
        for (std::size_t c = 0; c < cols; ++c) y(lik.m_destinations[dests[c]].edge, c) = 0;
        sums.move_flows(y, z, moves);
        r.counts = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(lik.m_features.size()));
        for (const auto d : dests) r.counts += lik.m_destinations[d].observed;
        r.counts -= expected_counts(lik.m_graph, lik.m_features, moves, entries);
        // near the edge of the convergent region G itself is huge and y may overflow
        if (!r.counts.allFinite() || !std::isfinite(r.nll)) return {false, 0, {}, {}};
        return r;
    }
};

namespace {

// With a team: every lane's seeds summed in lane order, as alone (FactorSeeds::add from lane 0,
// zeros for a lane without members), where this process's share of the reverse pass reads
// them (PathSums::seed_runs) and nowhere else. Each lane's seeds go from its process (lane l
// on process l mod N) to every other, there into one buffer per lane.
FactorSeeds lane_sum(const PathSums& sums, const std::vector<std::vector<std::size_t>>& members,
                     std::vector<FactorSeeds>& lane_seeds, const Team& team) {
    const auto n = static_cast<std::size_t>(team.size()),
               me = static_cast<std::size_t>(team.rank());
    constexpr std::size_t lanes = Likelihood::kLanes;
    auto here = [&](std::size_t l) { return l % n == me && !members[l].empty(); };
    auto spans = [](FactorSeeds& seeds, const std::vector<PathSums::SeedRun>& runs) {
        std::vector<Team::Span> out;
        for (const auto& r : runs)
            out.push_back({(seeds.*r.array).data() + r.first, r.count * sizeof(double)});
        return out;
    };
    const auto mine = sums.seed_runs(me, n);
    std::size_t reals = 0, longest = 0;
    for (const auto& r : mine) reals += r.count, longest = std::max(longest, r.count);
    std::vector<std::unique_ptr<double[]>> received(lanes);
    std::vector<std::vector<std::vector<Team::Span>>> from(n,
                                                           std::vector<std::vector<Team::Span>>(n));
    for (std::size_t l = 0; l < lanes; ++l) {
        if (members[l].empty()) continue;
        if (here(l)) {
            for (std::size_t q = 0; q < n; ++q)
                if (q != me) from[me][q] = spans(lane_seeds[l], sums.seed_runs(q, n));
            continue;
        }
        received[l] = std::make_unique_for_overwrite<double[]>(reals);
        auto& to = from[l % n][me];
        std::size_t at = 0;
        for (const auto& r : mine) {
            to.push_back({received[l].get() + at, r.count * sizeof(double)});
            at += r.count;
        }
    }
    team.exchange(from);
    // the sum goes into one of this process's lanes (each entry read before it is written)
    std::size_t into = lanes;
    for (std::size_t l = 0; l < lanes && into == lanes; ++l)
        if (here(l)) into = l;
    FactorSeeds total = into < lanes ? std::move(lane_seeds[into]) : sums.zero_seeds();
    const std::vector<double> zeros(
        std::any_of(members.begin(), members.end(), [](const auto& m) { return m.empty(); })
            ? longest
            : 0,
        0.0);
    std::array<const double*, lanes> lane{};
    std::size_t at = 0;
    for (const auto& r : mine) {
        double* out = (total.*r.array).data() + r.first;
        for (std::size_t l = 0; l < lanes; ++l)
            lane[l] = l == into            ? out
                      : here(l)            ? (lane_seeds[l].*r.array).data() + r.first
                      : members[l].empty() ? zeros.data()
                                           : received[l].get() + at;
        for (std::size_t i = 0; i < r.count; ++i) {
            double sum = lane[0][i];
            for (std::size_t l = 1; l < lanes; ++l) sum += lane[l][i];
            out[i] = sum;
        }
        at += r.count;
    }
    return total;
}

}  // namespace

std::size_t Likelihood::num_blocks() const { return (m_destinations.size() + kBlock - 1) / kBlock; }

Likelihood::Partial Likelihood::block_terms(const Eigen::VectorXd& theta, const NextBlock& next,
                                            std::span<const std::size_t> lanes, int threads,
                                            const Team* team) const {
    const auto k = static_cast<Eigen::Index>(m_features.size());
    if (theta.size() != k) throw std::invalid_argument("theta has the wrong size");
    Eigen::VectorXd edge_cost, transition_cost;
    graph::costs(m_features, theta, edge_cost, transition_cost);
    Partial out;
    const int n_threads = threads > 0 ? threads : omp_get_max_threads();
    const PathSums sums(m_pattern, edge_cost, transition_cost, n_threads, team);  // throws if < 0
    out.factor_nonzeros = sums.factor_nonzeros();
    if (!sums.convergent()) {
        out.diverged = true;
        return out;
    }
    const std::size_t nd = m_destinations.size();
    // Z(o, d) >= exp(-cost of any trip from o to d): where every trip of a destination costs
    // less than double_cost, its doubles (shifted, kSafeZ) cannot lose an origin; the others
    // are solved in Extended at once.
    const double shift = sums.double_factors_complete() ? kDoubleShift : 1.0;
    const double double_cost = std::log(shift) - std::log(kSafeZ) - 28;  // 1100 with the shift
    // Cheaper still: destinations whose trips all cost less than joint_cost (each of the two
    // solves, shifted by sqrt(shift), keeps its values far from underflow; 823 with the shift,
    // 547 without) are solved jointly, by solves restricted to what their edges reach
    // (PathSums::add_log_partitions) and one reverse pass of the factorisation for all of them.
    // The lanes split all joint destinations into kLanes shares (PathSums::joint_lanes),
    // whichever blocks and lanes this call computes: the sums are the same for any number of
    // threads or processes.
    const double joint_cost = std::log(shift) / 2 - std::log(kSafeZ) - 28;
    enum : char { kJoint, kNarrow, kWide };
    std::vector<char> how(nd);
    std::vector<std::size_t> joint;  // in destination order
    for (std::size_t d = 0; d < nd; ++d) {
        const auto& dest = m_destinations[d];
        double dearest = 0;
        for (std::size_t t = 0; t < dest.trip_counts.size(); ++t)
            dearest = std::max(dearest, theta.dot(dest.trip_counts[t]) +
                                            m_features.move_cost * dest.trip_moves[t]);
        how[d] = dearest > double_cost ? kWide : dearest <= joint_cost ? kJoint : kNarrow;
        if (how[d] == kJoint) joint.push_back(d);
    }
    // the lanes' expected counts need every lane's seeds: with a team, each process solves
    // lane l where l mod its size is its rank; alone, all lanes or none
    std::vector<std::size_t> want;
    if (team && team->size() > 1) {
        for (auto l = static_cast<std::size_t>(team->rank()); l < kLanes;
             l += static_cast<std::size_t>(team->size()))
            want.push_back(l);
    } else if (!lanes.empty()) {
        for (std::size_t l = 0; l < kLanes; ++l) want.push_back(l);
    }
    if (!std::equal(lanes.begin(), lanes.end(), want.begin(), want.end()))
        throw std::invalid_argument(team && team->size() > 1
                                        ? "block_terms: a process solves the lanes l mod its "
                                          "team's size, in order"
                                        : "block_terms: every lane, in order, or none");
    if (team && team->size() < 2) team = nullptr;
    std::vector<std::vector<std::size_t>> lane_members(kLanes);  // each in destination order
    {
        std::vector<graph::EdgeIndex> edges;
        for (const auto d : joint) edges.emplace_back(m_destinations[d].edge);
        const auto lane_of = sums.joint_lanes(edges, kLanes);
        for (std::size_t j = 0; j < joint.size(); ++j) lane_members[lane_of[j]].push_back(joint[j]);
    }

    // units: the lanes, then every block (those `next` gives are solved)
    const std::size_t units = lanes.size() + num_blocks();
    std::vector<BlockResult> results(units);
    std::vector<char> extended(units, 0), solved(units, 0);
    std::vector<double> seconds(units, 0);
    std::mutex next_mutex;
    bool taken_all = false;
    auto next_unit = [&]() -> std::optional<std::size_t> {
        const std::lock_guard lock(next_mutex);
        if (taken_all) return std::nullopt;
        const auto b = next();
        if (!b) {
            taken_all = true;
            return std::nullopt;
        }
        if (*b >= num_blocks() || solved[lanes.size() + *b])
            throw std::logic_error("block_terms: a block given twice or out of range");
        solved[lanes.size() + *b] = 1;
        return lanes.size() + *b;
    };
    // Destinations one by one (a block's, or what the joint solves could not take), in doubles
    // where they suffice, else in Extended (`wide`, made on first need); the terms added to r.
    auto alone = [&](BlockSolver<double>& fast, std::unique_ptr<BlockSolver<Extended>>& wide,
                     std::vector<std::size_t> narrow, std::vector<std::size_t> wide_ones,
                     BlockResult& r) {
        while (!narrow.empty()) {
            auto a = fast.run(narrow, shift, kSafeZ);
            if (a.in_range) {
                r.nll += a.nll;
                r.counts += a.counts;
                break;
            }
            // Near the edge of the convergent region doubles can overflow: what they name
            // (or all of them) goes to Extended too.
            if (a.out_of_range.empty() || a.out_of_range.size() == narrow.size()) {
                wide_ones.insert(wide_ones.end(), narrow.begin(), narrow.end());
                narrow.clear();
                break;
            }
            std::vector<std::size_t> kept;
            for (std::size_t c = 0, m = 0; c < narrow.size(); ++c)
                if (m < a.out_of_range.size() && a.out_of_range[m] == c)
                    wide_ones.push_back(narrow[c]), ++m;
                else
                    kept.push_back(narrow[c]);
            narrow = std::move(kept);
        }
        if (wide_ones.empty()) return false;
        std::sort(wide_ones.begin(), wide_ones.end());
        if (!wide) wide = std::make_unique<BlockSolver<Extended>>(*this, sums, theta);
        auto b = wide->run(wide_ones, Extended(1), Extended{});
        if (!b.in_range) {
            r = std::move(b);
            return true;
        }
        r.nll += b.nll;
        r.counts += b.counts;
        return true;
    };
    // a lane's members, kBlock at a time, alone
    auto lane_alone = [&](BlockSolver<double>& fast, std::unique_ptr<BlockSolver<Extended>>& wide,
                          const std::vector<std::size_t>& members, BlockResult& r) {
        bool any_extended = false;
        for (std::size_t j = 0; j < members.size() && r.in_range; j += kBlock)
            any_extended |= alone(fast, wide,
                                  {members.begin() + static_cast<std::ptrdiff_t>(j),
                                   members.begin() + static_cast<std::ptrdiff_t>(
                                                         std::min(members.size(), j + kBlock))},
                                  {}, r);
        return any_extended;
    };
    std::vector<FactorSeeds> lane_seeds(kLanes);  // the lanes this call solves
#pragma omp parallel num_threads(n_threads)
    {
        BlockSolver<double> fast(*this, sums, theta);
        std::unique_ptr<BlockSolver<Extended>> wide;  // made on first need
        auto unit = [&](std::size_t i) {
            auto& r = results[i];
            r = {true, 0, Eigen::VectorXd::Zero(k), {}};
            if (i >= lanes.size()) {
                const std::size_t first = (i - lanes.size()) * kBlock;
                std::vector<std::size_t> narrow, wide_ones;
                for (std::size_t d = first; d < std::min(nd, first + kBlock); ++d)
                    if (how[d] != kJoint) (how[d] == kWide ? wide_ones : narrow).push_back(d);
                extended[i] = alone(fast, wide, std::move(narrow), std::move(wide_ones), r);
                return;
            }
            const auto& members = lane_members[lanes[i]];
            if (members.empty()) return;
            FactorSeeds& seeds = lane_seeds[lanes[i]] = sums.zero_seeds();
            std::vector<std::size_t> unsolved;
            Eigen::VectorXd observed = Eigen::VectorXd::Zero(k);
            std::vector<PathSums::JointDestination> share;
            for (const auto d : members) {
                const auto& dest = m_destinations[d];
                share.push_back({graph::EdgeIndex(dest.edge), dest.origins});
            }
            const auto log_z = sums.add_log_partitions(share, shift, kSafeZ, seeds);
            for (std::size_t j = 0; j < members.size(); ++j) {
                const auto& dest = m_destinations[members[j]];
                if (!log_z[j]) {
                    unsolved.push_back(members[j]);
                    continue;
                }
                r.nll += *log_z[j] + theta.dot(dest.observed) + m_features.move_cost * dest.moves;
                observed += dest.observed;
            }
            // the expected counts of every lane come from one reverse pass (below)
            r.counts = observed;
            extended[i] = lane_alone(fast, wide, unsolved, r);
        };
        auto timed = [&](std::size_t i) {
            const auto start = std::chrono::steady_clock::now();
            unit(i);
            seconds[i] =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        };
        // lanes first: the larger tasks
#pragma omp for schedule(dynamic, 1) nowait
        for (std::size_t i = 0; i < lanes.size(); ++i) timed(i);
        while (const auto i = next_unit()) timed(*i);
    }
    // The joint destinations' expected counts: the seeds of every lane, summed in lane order,
    // in one reverse pass of the factorisation (PathSums::move_counts, in shares as the
    // factors are made). A lane without members adds zeros.
    const bool any_joint = std::any_of(lane_members.begin(), lane_members.end(),
                                       [](const auto& m) { return !m.empty(); });
    if (any_joint && (team || !lanes.empty())) {
        FactorSeeds total;
        if (team) {
            total = lane_sum(sums, lane_members, lane_seeds, *team);
        } else {
            for (auto& seeds : lane_seeds)
                if (seeds.l.empty()) seeds = sums.zero_seeds();
            total = std::move(lane_seeds[0]);
            for (std::size_t l = 1; l < kLanes; ++l) total.add(lane_seeds[l]);
        }
        std::vector<double> moves;
        Eigen::VectorXd entries;
        sums.move_counts(std::move(total), moves, n_threads, team);
        out.joint_expected = expected_counts(m_graph, m_features, moves, entries);
        // an overflow next to the edge of the convergent region, seen alike by every process:
        // each lane's members alone instead
        if (!out.joint_expected.allFinite()) {
            out.joint_expected.resize(0);
            BlockSolver<double> fast(*this, sums, theta);
            std::unique_ptr<BlockSolver<Extended>> wide;
            for (std::size_t i = 0; i < lanes.size(); ++i) {
                results[i] = {true, 0, Eigen::VectorXd::Zero(k), {}};
                extended[i] = lane_alone(fast, wide, lane_members[lanes[i]], results[i]);
            }
        }
    }
    for (std::size_t i = 0; i < lanes.size(); ++i)
        out.lanes.push_back({lanes[i],
                             {results[i].in_range, extended[i] != 0, results[i].nll,
                              std::move(results[i].counts), seconds[i]}});
    for (std::size_t i = lanes.size(); i < units; ++i)
        if (solved[i])
            out.blocks.push_back({i - lanes.size(),
                                  {results[i].in_range, extended[i] != 0, results[i].nll,
                                   std::move(results[i].counts), seconds[i]}});
    return out;
}

Evaluation Likelihood::sum_blocks(const Partial& all) const {
    const auto k = static_cast<Eigen::Index>(m_features.size());
    Evaluation result;
    result.trips = m_num_trips;
    result.gradient = Eigen::VectorXd::Zero(k);
    result.factor_nonzeros = all.factor_nonzeros;
    if (all.diverged) {
        result.diverged = true;
        result.nll = std::numeric_limits<double>::infinity();
        return result;
    }
    // blocks in block order, then lanes in lane order: the same sums for any thread count
    auto add = [&](const auto& units, std::size_t count, const char* what) {
        std::vector<const BlockTerms*> in_order(count, nullptr);
        for (const auto& [i, terms] : units) in_order.at(i) = &terms;
        for (const auto* terms : in_order) {
            if (!terms)
                throw std::invalid_argument(std::string("sum_blocks: a ") + what +
                                            "'s terms are missing");
            result.extended_blocks += terms->extended;
            if (!terms->in_range) {
                ++result.out_of_range;
                continue;
            }
            result.nll += terms->nll;
            result.gradient += terms->gradient;
        }
    };
    result.solve_blocks = num_blocks();
    add(all.blocks, num_blocks(), "block");
    add(all.lanes, kLanes, "lane");
    if (all.joint_expected.size() > 0) result.gradient -= all.joint_expected;
    if (result.out_of_range) result.nll = std::numeric_limits<double>::infinity();
    return result;
}

Evaluation Likelihood::evaluate(const Eigen::VectorXd& theta, int threads) const {
    std::size_t taken = 0;
    const NextBlock all = [&, n = num_blocks()]() -> std::optional<std::size_t> {
        if (taken == n) return std::nullopt;
        return taken++;
    };
    std::vector<std::size_t> lanes(kLanes);
    for (std::size_t l = 0; l < kLanes; ++l) lanes[l] = l;
    return sum_blocks(block_terms(theta, all, lanes, threads));
}

}  // namespace routepref::maxent
