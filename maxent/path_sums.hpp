#pragma once
// G = (I - M)^-1 for the move weights M[k, a] = exp(-cost of the move k -> a): G(k, a) is the
// summed weight exp(-cost) of every path from edge k to edge a (paths may pass a and come
// back). One sparse LU of I - M answers every MaxEnt question by triangular solves:
//   Z(k, d)  = G(k, d) / G(d, d)        (the destination absorbs; column of G, one solve)
//   G(o, .)  = row o of G               (destination posteriors; one transposed solve)
// and the forward pass of the likelihood (likelihood.cpp) is one transposed solve too.
//
// Why three scalar types. Z(o, d) is exp(-(cost of the o -> d trip)) times a factor >= 1, so a
// trip whose cost exceeds about 708 underflows a double; real trips on a city network cost
// that much at ordinary weights. A fill entry of the LU is itself a sum over paths and may be
// far below e^-708 too: the factors are computed in doubles (four times faster than x87) and
// kept where every entry stays above 1e-290, else computed again in long double (x87's 15-bit
// exponent). They are then kept three ways for the solves: in long double (the predictors'
// single columns), in double (the fast path, exact while a trip's Z stays far above
// e^-708 after a shift, see likelihood.cpp), and as Extended values (a double mantissa with
// a 64-bit exponent, extended.hpp), which lose nothing at any trip length, with no rescaling,
// no per-destination pass and no iteration, at a few times a double solve.
//
// Why this is stable. I - M is a Z-matrix (off-diagonal entries <= 0). It is a nonsingular
// M-matrix, i.e. the spectral radius of M is below 1 and every Z is finite, exactly when its
// LU without pivoting (under any symmetric reordering) has only positive pivots (Fiedler and
// Ptak 1962: all leading principal minors positive). So one factorisation with diagonal
// pivots both tests convergence and gives factors whose off-diagonal entries are <= 0: the
// triangular solves of a non-negative right-hand side only ever add non-negative terms, with
// no cancellation, and every entry of G e_d is accurate to a few units in the last place.
//
// Factorisation: a fill-reducing ordering (COLAMD or METIS's nested dissection, whichever
// fills less), then a left-looking sparse LU with diagonal pivots on the exact fill pattern
// (Gilbert and Peierls 1988), both in FactorPattern, which
// depends only on which moves exist: it is made once per likelihood and reused for every
// weight vector, so an evaluation pays only the numeric factorisation (Porto, 40k edges:
// 6 factor entries per edge, see docs/model.md for the measurements). The factors are plain
// compressed columns, which the triangular solves below use directly and transposed.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <utility>
#include <vector>

#include "graph/road_graph.hpp"
#include "maxent/extended.hpp"
#include "maxent/triangular_solves.hpp"

namespace routepref::maxent {

// Columns of right-hand sides or solutions: rows x width, stored row by row so that one
// factor entry updates every column at once. Blocks of doubles are the fast path; blocks of
// long doubles (LongBlock) reach down to e^-11355 (see above and solve()).
template <typename Scalar>
class BasicBlock {
  public:
    BasicBlock() = default;
    BasicBlock(std::size_t rows, std::size_t width) { reset(rows, width); }
    void reset(std::size_t rows, std::size_t width) {  // all zeros
        m_rows = rows, m_width = width;
        m_values.assign(rows * width, Scalar(0));
    }
    std::size_t rows() const { return m_rows; }
    std::size_t width() const { return m_width; }
    Scalar& operator()(std::size_t row, std::size_t col) { return m_values[row * m_width + col]; }
    Scalar operator()(std::size_t row, std::size_t col) const {
        return m_values[row * m_width + col];
    }
    Scalar* row(std::size_t r) { return m_values.data() + r * m_width; }
    const Scalar* row(std::size_t r) const { return m_values.data() + r * m_width; }

  private:
    std::size_t m_rows = 0, m_width = 0;
    std::vector<Scalar> m_values;
};
using Block = BasicBlock<double>;
using LongBlock = BasicBlock<long double>;

// The processes of a distributed evaluation (mpi/), for what every one of them needs whole:
// the move weights and the factors are made in shares, one per process, and exchanged, the
// same to the bit as one process makes them alone.
class Team {
  public:
    // Bytes at one place in memory.
    struct Span {
        void* data;
        std::size_t bytes;
    };
    virtual ~Team() = default;
    virtual int rank() const = 0;
    virtual int size() const = 0;
    // `from[r][q]`: the places that process r has filled and process q wants (none where q is
    // r), each process naming its own: where it sends from (`from[rank()][q]`) and where what
    // it takes lands (`from[r][rank()]`), a pair's two lists of the same sizes in the same
    // order; afterwards every process holds what it wants (mpi::CommTeam: through shared
    // memory where all share a node, else one MPI_Alltoallw, each place sent where it is).
    virtual void exchange(std::span<const std::vector<std::vector<Span>>> from) const = 0;
    // `from[r]`: the places that process r has filled and every other process wants.
    void share(std::span<const std::vector<Span>> from) const;
    // Bytes from one process to every other, in order, for work in turns that waits on each
    // other's results one at a time (the top of the factorisation). `post` returns at once
    // and its bytes must stay until `settle`; `take` waits for the next bytes that process
    // `from` posted (exactly as many); `settle` waits until this process's posts are taken.
    virtual void post(std::span<const std::byte> bytes) const = 0;
    virtual void take(int from, std::span<std::byte> bytes) const = 0;
    virtual void settle() const = 0;
    // Whether process `from` has posted bytes this process has not taken yet; never waits.
    virtual bool posted(int from) const = 0;
};

// The elimination structure of I - M: the fill-reducing symmetric ordering and the patterns of
// the LU factors. It depends on the graph and the active part only, never on the weights.
class FactorPattern {
  public:
    enum class Ordering {
        fewest_entries,     // both below, the one with fewer factor entries kept
        colamd,             // COLAMD (Eigen's), for an LU of A
        nested_dissection,  // METIS's nested dissection of A + A^T
    };
    // `active` as in PathSums; copied. With `fewest_entries` and two threads or more, the two
    // orderings' patterns are made at once (nested dissection's here, COLAMD's on a thread of
    // its own, stopped once it has more entries than nested dissection's): the same pattern.
    explicit FactorPattern(const graph::RoadGraph& graph, const std::vector<char>* active = nullptr,
                           Ordering ordering = Ordering::fewest_entries, int threads = 1);
    // The patterns of several active sets on one graph, made by a team at once: set i's on
    // process i mod the team's size, then sent to all. Where the team has more processes than
    // sets, set i's COLAMD pattern is made on process i + the number of sets at the same time
    // as its nested dissection's (`fewest_entries`), stopped once it has more entries. Each is
    // the pattern one process makes alone.
    static std::vector<std::shared_ptr<const FactorPattern>> made_by(
        const Team& team, const graph::RoadGraph& graph, std::span<const std::vector<char>> active,
        Ordering ordering = Ordering::fewest_entries, int threads = 1);
    const graph::RoadGraph& graph() const { return m_graph; }
    Ordering ordering() const { return m_ordering; }  // the one used
    std::size_t factor_entries() const {
        return m_l_row.size() + m_u_row.size() + m_position.size();
    }
    // The columns (elimination positions) in `groups` sets that the left-looking LU can make
    // at the same time, each needing only columns of its own, and the columns left above them
    // (`top`, made after all groups): whole subtrees of the elimination tree of A + A^T, which
    // holds every column a column of the LU reads, given out by their work (multiply-adds).
    // A top column's updates from a group's columns are that group's work (PathSums::factorise
    // and move_counts make them there), so each update counts where its source column is.
    struct Split {
        std::vector<std::vector<std::uint32_t>> groups;  // each in increasing position
        std::vector<std::uint32_t> top;                  // in increasing position
        std::vector<double> group_work;
        double top_work = 0;
        // per column: its group, or groups.size() for the top
        std::vector<std::uint32_t> group_of;
        // per column of a group: where the top's rows of its L column begin. A column's rows
        // of L are ancestors of it in the elimination tree, on one path up, and the top's
        // ancestors lie above every group's, so they come last.
        std::vector<std::uint32_t> l_top_start;
        // per group: the entries of the top's columns of U and of A in the group's rows, in
        // column order (what the group makes for the top, and sends with a team)
        std::vector<std::vector<std::uint32_t>> top_u, top_a;
        // per top column (in top's order): the group that leads it, i.e. whose columns are
        // the first rows of its U column (or groups.size() where a top row is first), and the
        // entry of U where that run ends. The lead makes those updates of the column's top
        // rows too, in its own run and in the same order, and leaves the sums in the column's
        // places (of U in the top's rows, of L, its pivot); the top goes on from there.
        std::vector<std::uint32_t> lead, lead_end;
        // per group: those places in the columns it leads, in column order (sent with a team)
        std::vector<std::vector<std::uint32_t>> lead_u, lead_l, lead_pivot;
    };
    // Made on first need for each number of groups (>= 2), then kept.
    const Split& split(std::size_t groups) const;

  private:
    friend class PathSums;
    struct Unmade {};
    // Only the active moves: make() or made_by() fills in the rest.
    FactorPattern(const graph::RoadGraph& graph, const std::vector<char>* active, Unmade);
    void make(Ordering ordering, int threads);
    // COLAMD's pattern where `colamd_made` and it has no more entries than this one (nested
    // dissection's) into this one.
    void keep_fewer(FactorPattern& colamd, bool colamd_made);
    // Fills in everything below for the ordering `position`; false (and all of it empty) as
    // soon as the factors would have more than `most_entries()` (as factor_entries() counts;
    // asked at the first column and every 256th after).
    bool structure(
        std::vector<std::uint32_t> position, const std::function<std::size_t()>& most_entries = [] {
            return std::numeric_limits<std::size_t>::max();
        });
    // The arrays structure() fills.
    std::vector<std::vector<std::uint32_t>*> arrays();

    const graph::RoadGraph& m_graph;
    Ordering m_ordering = Ordering::colamd;
    std::vector<char> m_active_moves;  // per transition: both its edges are active
    // Elimination position of each edge.
    std::vector<std::uint32_t> m_position;
    // The off-diagonal entries of column j of P (I - M) P^T: row positions and transitions.
    std::vector<std::uint32_t> m_a_start, m_a_row, m_a_transition;
    // L (unit lower, strictly lower part) and U (strictly upper part), compressed columns in
    // elimination positions, rows in increasing order; U's diagonal apart.
    std::vector<std::uint32_t> m_l_start, m_l_row, m_u_start, m_u_row;
    // U's strict upper part by rows: columns, and each entry's index in m_u_row.
    std::vector<std::uint32_t> m_ur_start, m_ur_col, m_ur_entry;
    mutable std::mutex m_split_mutex;
    mutable std::map<std::size_t, std::unique_ptr<const Split>> m_splits;
};

// Derivatives of a sum of log G entries with respect to the entries of the factors: L's and
// U's strict parts (U's by rows, as FactorPattern keeps them) and U's pivots. What
// PathSums::add_log_partitions adds to and PathSums::move_counts turns into derivatives with
// respect to the move weights.
struct FactorSeeds {
    std::vector<double> l, u, pivot;
    void add(const FactorSeeds& other);
};

class PathSums {
  public:
    // Move costs are transition_cost[t] + edge_cost[target(t)], all >= 0 (throws otherwise).
    // With `active` (one flag per edge), only moves between active edges count: G is then
    // that of the active part, exact for every origin and destination whose paths stay in
    // it, and cycles elsewhere (a loop the paths can never reach) cannot make it diverge.
    PathSums(const graph::RoadGraph& graph, const Eigen::VectorXd& edge_cost,
             const Eigen::VectorXd& transition_cost, const std::vector<char>* active = nullptr);
    // The same on a pattern made before: a likelihood makes one for all its evaluations. The
    // move weights and the factors are made on `threads` threads, or with a `team` in a share
    // per process (one thread each for the factors): the same values for any number.
    PathSums(std::shared_ptr<const FactorPattern> pattern, const Eigen::VectorXd& edge_cost,
             const Eigen::VectorXd& transition_cost, int threads = 1, const Team* team = nullptr);

    // Spectral radius of M below 1 (every pivot positive): G exists and every Z is finite.
    // When false, nothing else may be called.
    bool convergent() const { return m_convergent; }
    // Every factor entry is far above the double underflow limit (1e-290), so the factors in
    // doubles lost nothing: solves in doubles lose only values of the solution below e^-708.
    // Where false, they lost entries below 1e-290, which only trips with Z far below that
    // could notice (likelihood.cpp), and the long double factors are made when first asked for.
    bool double_factors_complete() const { return m_double_complete; }
    std::size_t factor_nonzeros() const {
        return m_pattern->m_l_row.size() + m_pattern->m_u_row.size() + m_pattern->m_position.size();
    }

    // x <- G x, i.e. solves (I - M) X = B for every column of x; and x <- G^T x. In doubles
    // every value below about e^-708 (and every factor entry) is lost to underflow: exact for
    // the entries that matter as long as the values asked for stay far above that (a trip's
    // Z above e^-600, see likelihood.cpp); long doubles lose nothing above e^-11355 and
    // Extended values nothing at all.
    template <typename Scalar>
    void solve(BasicBlock<Scalar>& x) const;
    template <typename Scalar>
    void solve_transposed(BasicBlock<Scalar>& x) const;
    // s G(from, to) and s G(to, to): two entries of the column solve() gives for s e_to, equal
    // to its to the bit, from the part of the solve between the two edges' positions (on
    // average about half of it, and no block to permute). The probability of one route.
    template <typename Scalar>
    std::pair<Scalar, Scalar> from_and_to(graph::EdgeIndex from, graph::EdgeIndex to,
                                          Scalar s) const;
    // The expected move counts of the likelihood's forward pass (likelihood.cpp):
    // out[t] = m(t) * sum over columns of y(source of t, c) z(target of t, c), for double
    // and Extended blocks.
    template <typename Scalar>
    void move_flows(const BasicBlock<Scalar>& y, const BasicBlock<Scalar>& z,
                    std::vector<double>& out) const;
    // Move weights exp(-cost) per transition.
    const std::vector<long double>& move_weights() const { return m_weight; }

    // The likelihood's log partition functions of many destinations without a pass over the
    // whole graph: G(o, d) = (U^-T e_o) . (L^-1 e_d), two solves that start from one edge
    // each and touch only the positions it reaches in the factors (for nested dissection,
    // about the separators above it), run in blocks of columns that reach nearly the same
    // positions. Returns per destination sum_i c_i log Z(o_i, d), Z = G(o, d) / G(d, d), and
    // adds the derivatives with respect to the factors to `seeds` (the same solves run
    // backwards). In doubles, the two solves shifted by sqrt(shift) each; a destination's
    // result is empty, and nothing of it is added, where one of its origins' shift G(o, d) is
    // not above `safe` or not finite (or its shift G(d, d) is below shift).
    struct JointDestination {
        graph::EdgeIndex edge;
        std::span<const std::pair<std::uint32_t, double>> origins;  // (origin edge, trips)
    };
    std::vector<std::optional<double>> add_log_partitions(std::span<const JointDestination> dests,
                                                          double shift, double safe,
                                                          FactorSeeds& seeds) const;
    // Which of `lanes` shares each destination goes to, for add_log_partitions to solve each
    // share in one call: by elimination position in runs of its block width, the runs dealt
    // out in turn. A run is then one of its blocks (as in one call for all), and the shares,
    // with runs from everywhere in the network, cost nearly the same. With the wide width,
    // each share gets as many whole runs, and the rest is cut into one nearly equal piece per
    // share, its last block (solved half as wide where it fits).
    std::vector<std::uint32_t> joint_lanes(std::span<const graph::EdgeIndex> destinations,
                                           std::size_t lanes) const;
    // Zeros of the sizes add_log_partitions adds to.
    FactorSeeds zero_seeds() const;
    // A run of consecutive entries of one of FactorSeeds' arrays.
    struct SeedRun {
        std::vector<double> FactorSeeds::*array;
        std::size_t first, count;
    };
    // The entries of seeds that process `process` of `processes` reads in move_counts with a
    // team: its group's and the top's columns of L and pivots, and their rows of U.
    std::vector<SeedRun> seed_runs(std::size_t process, std::size_t processes) const;
    // From the derivatives of a sum of log G entries with respect to the factors, its
    // derivatives with respect to the move weights times the weights (for the likelihood: the
    // expected count of each move), by reverse-mode differentiation of the numeric LU: one
    // pass back over the factorisation, at about twice its cost, whatever the number of
    // destinations. From the factors in doubles: exact as add_log_partitions' values are. On
    // `threads` threads, or with a `team` in a share per process (one thread each), as the
    // factors are made: the same counts for any number.
    // `seeds` by value: a caller done with them moves them in (on the 300k grid 72 MB of L's).
    void move_counts(FactorSeeds seeds, std::vector<double>& out, int threads = 1,
                     const Team* team = nullptr) const;

    // The factors in Scalar (double, long double or Extended), as the solves take them.
    template <typename Scalar>
    Factors<Scalar> factors() const;

  private:
    std::size_t joint_width() const;  // add_log_partitions' block width
    std::shared_ptr<const FactorPattern> m_pattern;
    bool m_convergent = false;
    bool m_double_complete = false;
    std::vector<long double> m_weight;
    std::vector<double> m_weight_double;  // the same, rounded (0 below a double's range)
    template <typename Scalar>
    struct Values {
        std::vector<Scalar> l, u, inverse_diag;  // U's diagonal inverted: x87 divides slowly
        std::vector<Scalar> pivot;               // U's diagonal itself (the reverse pass)
    };
    template <typename To, typename From>
    static void assign(Values<To>& to, const Values<From>& from) {
        to.l.assign(from.l.begin(), from.l.end());
        to.u.assign(from.u.begin(), from.u.end());
        to.inverse_diag.assign(from.inverse_diag.begin(), from.inverse_diag.end());
        to.pivot.assign(from.pivot.begin(), from.pivot.end());
    }
    enum class Factorisation {
        not_convergent,  // a pivot is not positive: I - M is not a nonsingular M-matrix
        complete,        // every pivot positive, every entry of the factors at or above 1e-290
        incomplete,      // every pivot positive, some entry below 1e-290 (or not finite)
    };
    // The numeric LU on the pattern (path_sums.cpp), in Real: with more than one thread or a
    // team, the groups of FactorPattern::split at once (every column is made by the same
    // operations in the same order, so the factors are the same to the bit).
    template <typename Real>
    Factorisation factorise(const std::vector<Real>& weight, Values<Real>& v, int threads = 1,
                            const Team* team = nullptr) const;
    // in long double, made on first need (a copy of the doubles where they are complete)
    mutable std::once_flag m_long_once;
    mutable Values<long double> m_long;
    const Values<long double>& long_values() const;
    Values<double> m_double;          // the factors in doubles (complete or not)
    std::vector<double> m_u_by_rows;  // m_double.u in FactorPattern's row order
    // the factors and move weights with their exponents apart, made on first need
    struct ExtendedCopy {
        Values<Extended> values;
        std::vector<Extended> weights;
    };
    mutable std::once_flag m_extended_once;
    mutable ExtendedCopy m_extended;
    const ExtendedCopy& extended() const;
    void u_by_rows();  // fills m_u_by_rows
};

}  // namespace routepref::maxent
