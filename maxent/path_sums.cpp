#include "maxent/path_sums.hpp"

#include <Eigen/OrderingMethods>
#include <Eigen/Sparse>
#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <iostream>
#include <iterator>
#include <mutex>
#include <numeric>
#include <queue>
#include <stdexcept>
#include <thread>

// After <iostream>: Eigen's METIS header uses std::cerr without including it.
#include <Eigen/MetisSupport>

namespace routepref::maxent {

namespace {

using Pattern = Eigen::SparseMatrix<double>;
using Permutation = Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int>;

// The pattern of I - M over the active moves, for the orderings: column a holds the moves
// into a.
Pattern matrix_of(const graph::RoadGraph& graph, const std::vector<char>& active_moves) {
    const std::size_t n = graph.num_edges(), nt = graph.num_transitions();
    const auto sources = graph.transition_sources(), targets = graph.transition_targets();
    std::vector<Eigen::Triplet<double>> entries;
    entries.reserve(n + nt);
    for (std::size_t e = 0; e < n; ++e) entries.emplace_back(e, e, 1.0);
    for (std::size_t t = 0; t < nt; ++t)
        if (active_moves[t]) entries.emplace_back(sources[t], targets[t], 1.0);
    Pattern a(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(n));
    a.setFromTriplets(entries.begin(), entries.end());
    a.makeCompressed();
    return a;
}

// COLAMD orders the columns for an LU of A (Eigen's wrapper gives each column's position).
std::vector<std::uint32_t> colamd(const Pattern& a) {
    Permutation perm;
    Eigen::COLAMDOrdering<int>()(a, perm);
    return {perm.indices().data(), perm.indices().data() + perm.size()};
}

// METIS's nested dissection of A + A^T. Eigen's wrapper gives the edge at each position (the
// inverse permutation, as its Cholesky solvers use it): inverted here.
std::vector<std::uint32_t> nested_dissection(const Pattern& a) {
    Permutation at;
    {
        // METIS keeps its random generator's state in a global: calls at once would share it
        static std::mutex one_at_a_time;
        const std::lock_guard lock(one_at_a_time);
        Eigen::MetisOrdering<int>()(a, at);
    }
    std::vector<std::uint32_t> position(static_cast<std::size_t>(at.size()));
    for (std::size_t j = 0; j < position.size(); ++j)
        position[static_cast<std::size_t>(at.indices()[static_cast<Eigen::Index>(j)])] =
            static_cast<std::uint32_t>(j);
    return position;
}

}  // namespace

bool FactorPattern::structure(std::vector<std::uint32_t> position,
                              const std::function<std::size_t()>& most_entries) {
    const std::size_t n = m_graph.num_edges();
    const auto sources = m_graph.transition_sources();
    m_position = std::move(position);
    // The moves of column j of P A P^T (a self-loop's on the diagonal).
    std::vector<std::uint32_t> edge_at(n);
    for (std::size_t e = 0; e < n; ++e) edge_at[m_position[e]] = static_cast<std::uint32_t>(e);
    const auto first_in = m_graph.first_in(), in = m_graph.in_transitions();
    m_a_start.assign(1, 0), m_a_row.clear(), m_a_transition.clear();
    for (std::size_t j = 0; j < n; ++j) {
        const auto e = edge_at[j];
        for (auto i = first_in[e]; i < first_in[e + 1]; ++i) {
            const auto t = in[i];
            if (!m_active_moves[t]) continue;
            m_a_row.push_back(m_position[sources[t]]);
            m_a_transition.push_back(t);
        }
        m_a_start.push_back(static_cast<std::uint32_t>(m_a_row.size()));
    }

    // The fill pattern, column by column: with diagonal pivots, the rows of column j of L and
    // U are the rows reachable from A(:, j)'s through the columns of L already made (each row
    // i < j of the column leads on to L(:, i)'s rows). The search follows each L column only
    // up to its prune point (Eisenstat and Liu 1992): once U(i, j) and L(j, i) are both
    // entries, every row r > j of L(:, i) is a row of L(:, j) too (the fill of U(i, j) times
    // L(r, i)), so any later column reaches r through j, and L(:, i)'s rows past j can be left
    // out of the search. The rows found are the same; on the 274 x 274 grid nested
    // dissection's pattern took 0.52 s instead of 2.0 s.
    std::vector<std::uint32_t> mark(n, UINT32_MAX), stack, rows;
    std::vector<std::uint32_t> search_end;  // per column of L: where its search stops
    search_end.reserve(n);
    m_l_start.assign(1, 0), m_l_row.clear();
    m_u_start.assign(1, 0), m_u_row.clear();
    std::size_t most = 0;
    for (std::uint32_t j = 0; j < n; ++j) {
        if (j % 256 == 0) most = most_entries();
        rows.clear();
        mark[j] = j;
        for (auto p = m_a_start[j]; p < m_a_start[j + 1]; ++p)
            if (const auto r = m_a_row[p]; mark[r] != j) mark[r] = j, stack.push_back(r);
        while (!stack.empty()) {
            const auto i = stack.back();
            stack.pop_back();
            rows.push_back(i);
            if (i > j) continue;
            for (auto p = m_l_start[i]; p < search_end[i]; ++p)
                if (const auto r = m_l_row[p]; mark[r] != j) mark[r] = j, stack.push_back(r);
        }
        std::sort(rows.begin(), rows.end());
        const auto split = std::lower_bound(rows.begin(), rows.end(), j);
        m_u_row.insert(m_u_row.end(), rows.begin(), split);
        m_l_row.insert(m_l_row.end(), split, rows.end());
        m_l_start.push_back(static_cast<std::uint32_t>(m_l_row.size()));
        m_u_start.push_back(static_cast<std::uint32_t>(m_u_row.size()));
        search_end.push_back(m_l_start[j + 1]);
        // columns i with U(i, j): pruned after row j where L(j, i) is an entry, once (a later
        // pair would prune less)
        for (auto p = m_u_start[j]; p < m_u_start[j + 1]; ++p) {
            const auto i = m_u_row[p];
            if (search_end[i] != m_l_start[i + 1]) continue;
            const auto* first = m_l_row.data() + m_l_start[i];
            const auto* last = m_l_row.data() + m_l_start[i + 1];
            const auto* at = std::lower_bound(first, last, j);
            if (at != last && *at == j)
                search_end[i] = static_cast<std::uint32_t>(at + 1 - m_l_row.data());
        }
        if (m_l_row.size() + m_u_row.size() + n > most) {
            for (auto* a : arrays()) *a = {};
            return false;
        }
    }

    // U by rows as well, for the solves with U^T that start from one edge (path_sums.hpp):
    // row i's columns in increasing order, with each entry's place in the columns.
    m_ur_start.assign(n + 1, 0);
    for (const auto i : m_u_row) ++m_ur_start[i + 1];
    for (std::size_t i = 0; i < n; ++i) m_ur_start[i + 1] += m_ur_start[i];
    m_ur_col.resize(m_u_row.size());
    m_ur_entry.resize(m_u_row.size());
    std::vector<std::uint32_t> next(m_ur_start.begin(), m_ur_start.end() - 1);
    for (std::uint32_t j = 0; j < n; ++j)
        for (auto p = m_u_start[j]; p < m_u_start[j + 1]; ++p) {
            const auto at = next[m_u_row[p]]++;
            m_ur_col[at] = j;
            m_ur_entry[at] = p;
        }
    return true;
}

std::vector<std::vector<std::uint32_t>*> FactorPattern::arrays() {
    return {&m_position, &m_a_start, &m_a_row,    &m_a_transition, &m_l_start, &m_l_row,
            &m_u_start,  &m_u_row,   &m_ur_start, &m_ur_col,       &m_ur_entry};
}

FactorPattern::FactorPattern(const graph::RoadGraph& graph, const std::vector<char>* active,
                             Ordering ordering, int threads)
    : FactorPattern(graph, active, Unmade{}) {
    make(ordering, threads);
}

FactorPattern::FactorPattern(const graph::RoadGraph& graph, const std::vector<char>* active, Unmade)
    : m_graph(graph) {
    const std::size_t nt = graph.num_transitions();
    const auto sources = graph.transition_sources(), targets = graph.transition_targets();
    m_active_moves.assign(nt, 1);
    if (active)
        for (std::size_t t = 0; t < nt; ++t)
            m_active_moves[t] = (*active)[sources[t]] && (*active)[targets[t]];
}

namespace {
// The one rule, alone and in a team: COLAMD's pattern is kept where it was made in full (not
// stopped) with no more entries than nested dissection's.
bool colamd_kept(bool colamd_made, std::size_t colamd_entries, std::size_t nested_entries) {
    return colamd_made && colamd_entries <= nested_entries;
}
}  // namespace

void FactorPattern::keep_fewer(FactorPattern& colamd, bool colamd_made) {
    m_ordering = Ordering::nested_dissection;
    if (!colamd_kept(colamd_made, colamd.factor_entries(), factor_entries())) return;
    const auto mine = arrays(), theirs = colamd.arrays();
    for (std::size_t i = 0; i < mine.size(); ++i) std::swap(*mine[i], *theirs[i]);
    m_ordering = Ordering::colamd;
}

void FactorPattern::make(Ordering ordering, int threads) {
    const auto a = matrix_of(m_graph, m_active_moves);
    // Neither ordering wins everywhere (docs/model.md): COLAMD on street networks (Porto: 6.0
    // factor entries per edge against 6.5), nested dissection on grids (100 x 100: 46 against
    // 85). With `fewest_entries` both are worked out and the sparser kept: the patterns cost
    // far less than the evaluations that reuse them. COLAMD's stops as soon as it has more
    // entries than nested dissection's (on the 274 x 274 grid it would have 41 million,
    // three times as many, and take 6.5 s of the two orderings' 9.7 s): made after it on one
    // thread, at the same time on two (ties go to COLAMD either way).
    if (ordering == Ordering::colamd || m_graph.num_edges() < 2) {  // METIS wants 2 vertices
        structure(colamd(a));
        m_ordering = Ordering::colamd;
        return;
    }
    if (ordering == Ordering::nested_dissection) {
        structure(nested_dissection(a));
        m_ordering = Ordering::nested_dissection;
        return;
    }
    FactorPattern other(m_graph, nullptr, Unmade{});
    other.m_active_moves = m_active_moves;
    std::atomic<std::size_t> most{std::numeric_limits<std::size_t>::max()};
    auto make_colamd = [&] { return other.structure(colamd(a), [&] { return most.load(); }); };
    bool colamd_made = false;
    if (threads < 2) {
        structure(nested_dissection(a));
        most = factor_entries();
        colamd_made = make_colamd();
    } else {
        std::exception_ptr failed;
        std::thread beside([&] {
            try {
                colamd_made = make_colamd();
            } catch (...) {
                failed = std::current_exception();
            }
        });
        try {
            structure(nested_dissection(a));
        } catch (...) {
            most = 0;  // stops the other at its next look
            beside.join();
            throw;
        }
        most = factor_entries();
        beside.join();
        if (failed) std::rethrow_exception(failed);
    }
    keep_fewer(other, colamd_made);
}

std::vector<std::shared_ptr<const FactorPattern>> FactorPattern::made_by(
    const Team& team, const graph::RoadGraph& graph, std::span<const std::vector<char>> active,
    Ordering ordering, int threads) {
    const std::size_t processes = static_cast<std::size_t>(team.size()), count = active.size();
    const auto me = static_cast<std::size_t>(team.rank());
    // set i on its owner; its COLAMD pattern on a helper where a process is left for it
    auto owner = [&](std::size_t i) { return i % processes; };
    auto helper = [&](std::size_t i) -> std::optional<std::size_t> {
        if (ordering != Ordering::fewest_entries || graph.num_edges() < 2 || count + i >= processes)
            return std::nullopt;
        return count + i;
    };
    std::vector<std::shared_ptr<FactorPattern>> made(count);
    std::vector<std::size_t> maker(count);  // whose pattern is kept, once known
    // what the owner and the helper post: nested dissection's entries; COLAMD's kept or not
    std::vector<std::uint64_t> entries(count), kept(count);
    for (std::size_t i = 0; i < count; ++i) {
        made[i] = std::shared_ptr<FactorPattern>(new FactorPattern(graph, &active[i], Unmade{}));
        maker[i] = owner(i);
        if (owner(i) == me && !helper(i)) made[i]->make(ordering, threads);
    }
    auto as_bytes = [](std::uint64_t& v) {
        return std::span<std::byte>(reinterpret_cast<std::byte*>(&v), sizeof v);
    };
    // An owner with a helper owns no other set, and a helper is no owner (i < count <= i +
    // count): each makes its part first, then everyone takes what it has not.
    std::vector<char> taken(count, 0);  // the owner's count, by everyone but the owner
    auto take_count = [&](std::size_t i) {
        if (!taken[i]) team.take(static_cast<int>(owner(i)), as_bytes(entries[i]));
        taken[i] = 1;
    };
    for (std::size_t i = 0; i < count; ++i) {
        if (const auto h = helper(i); h && me == owner(i)) {
            made[i]->structure(nested_dissection(matrix_of(graph, made[i]->m_active_moves)));
            entries[i] = made[i]->factor_entries();
            team.post(as_bytes(entries[i]));
        } else if (h && me == *h) {
            const bool colamd_made =
                made[i]->structure(colamd(matrix_of(graph, made[i]->m_active_moves)), [&] {
                    if (!taken[i] && team.posted(static_cast<int>(owner(i)))) take_count(i);
                    return taken[i] ? entries[i] : std::numeric_limits<std::size_t>::max();
                });
            take_count(i);
            kept[i] = colamd_kept(colamd_made, made[i]->factor_entries(), entries[i]);
            team.post(as_bytes(kept[i]));
        }
    }
    for (std::size_t i = 0; i < count; ++i) {
        const auto h = helper(i);
        if (!h) continue;
        if (me != owner(i)) take_count(i);
        if (me != *h) team.take(static_cast<int>(*h), as_bytes(kept[i]));
        maker[i] = kept[i] ? *h : owner(i);
        made[i]->m_ordering = kept[i] ? Ordering::colamd : Ordering::nested_dissection;
    }
    // each pattern's ordering and array sizes from its maker, then the arrays themselves
    const std::size_t per_pattern = count ? made[0]->arrays().size() : 0;
    std::vector<std::uint64_t> sizes(count * (per_pattern + 1), 0);
    std::vector<std::vector<Team::Span>> from(processes);
    for (std::size_t i = 0; i < count; ++i) {
        auto* at = sizes.data() + i * (per_pattern + 1);
        if (maker[i] == me) {
            at[0] = static_cast<std::uint64_t>(made[i]->m_ordering);
            const auto arrays = made[i]->arrays();
            for (std::size_t a = 0; a < per_pattern; ++a) at[a + 1] = arrays[a]->size();
        }
        from[maker[i]].push_back({at, (per_pattern + 1) * sizeof(std::uint64_t)});
    }
    team.share(from);
    for (auto& f : from) f.clear();
    for (std::size_t i = 0; i < count; ++i) {
        const auto* at = sizes.data() + i * (per_pattern + 1);
        made[i]->m_ordering = static_cast<Ordering>(at[0]);
        const auto arrays = made[i]->arrays();
        for (std::size_t a = 0; a < per_pattern; ++a) {
            arrays[a]->resize(at[a + 1]);
            if (at[a + 1])
                from[maker[i]].push_back(
                    {arrays[a]->data(), arrays[a]->size() * sizeof(std::uint32_t)});
        }
    }
    team.share(from);
    team.settle();
    return {made.begin(), made.end()};
}

const FactorPattern::Split& FactorPattern::split(std::size_t groups) const {
    std::lock_guard lock(m_split_mutex);
    auto& kept = m_splits[groups];
    if (kept) return *kept;
    const std::size_t n = m_position.size();
    constexpr auto kNone = UINT32_MAX;
    // The elimination tree of A + A^T (Liu 1986, with path compression): a column's parent is
    // the first later column that the Cholesky factor of A + A^T links it to. The LU without
    // pivoting fills no more than that factor (George and Ng 1987), so every column that
    // column j of the LU reads (the rows of U(:, j)) lies in j's subtree, and disjoint
    // subtrees can be factorised at the same time.
    std::vector<std::uint32_t> below_start(n + 1, 0), below;  // neighbours i < j of j
    for (std::uint32_t j = 0; j < n; ++j)
        for (auto p = m_a_start[j]; p < m_a_start[j + 1]; ++p)
            if (const auto r = m_a_row[p]; r != j) ++below_start[std::max(r, j) + 1];
    std::partial_sum(below_start.begin(), below_start.end(), below_start.begin());
    below.resize(below_start[n]);
    std::vector<std::uint32_t> next(below_start.begin(), below_start.end() - 1);
    for (std::uint32_t j = 0; j < n; ++j)
        for (auto p = m_a_start[j]; p < m_a_start[j + 1]; ++p)
            if (const auto r = m_a_row[p]; r != j) below[next[std::max(r, j)]++] = std::min(r, j);
    std::vector<std::uint32_t> parent(n, kNone), ancestor(n, kNone);
    for (std::uint32_t j = 0; j < n; ++j)
        for (auto p = below_start[j]; p < below_start[j + 1]; ++p) {
            auto r = below[p];
            while (ancestor[r] != kNone && ancestor[r] != j) r = std::exchange(ancestor[r], j);
            if (ancestor[r] == kNone) ancestor[r] = j, parent[r] = j;
        }
    // Each column's work (multiply-adds, entries written) and each subtree's: a column's own,
    // and its updates of later columns (one per entry of its row of U, each its L column
    // long), which its group makes whether the later column is the group's or the top's.
    std::vector<double> work(n), subtree(n, 0);
    for (std::uint32_t j = 0; j < n; ++j) {
        const double l_entries = m_l_start[j + 1] - m_l_start[j];
        work[j] = 1 + (m_a_start[j + 1] - m_a_start[j]) + l_entries +
                  (m_ur_start[j + 1] - m_ur_start[j]) * (1 + l_entries);
    }
    std::vector<std::uint32_t> child_start(n + 1, 0), child(n);
    for (std::uint32_t j = 0; j < n; ++j) {
        subtree[j] += work[j];
        if (parent[j] != kNone) subtree[parent[j]] += subtree[j], ++child_start[parent[j] + 1];
    }
    std::partial_sum(child_start.begin(), child_start.end(), child_start.begin());
    next.assign(child_start.begin(), child_start.end() - 1);
    for (std::uint32_t j = 0; j < n; ++j)
        if (parent[j] != kNone) child[next[parent[j]]++] = j;

    // The subtrees are given out largest first, each to the group with the least work so far
    // (LPT). While the largest is more than a group's share, its root goes to the top and its
    // children become subtrees of their own; a few splits more are tried past that, and the
    // number of splits that finishes soonest (top work plus the busiest group's) is kept.
    using Tree = std::pair<double, std::uint32_t>;  // (work, root): the largest first, ties alike
    auto roots = [&] {
        std::priority_queue<Tree> q;
        for (std::uint32_t j = 0; j < n; ++j)
            if (parent[j] == kNone) q.emplace(subtree[j], j);
        return q;
    };
    auto open = [&](std::priority_queue<Tree>& q) {
        const auto r = q.top().second;
        q.pop();
        for (auto c = child_start[r]; c < child_start[r + 1]; ++c)
            q.emplace(subtree[child[c]], child[c]);
        return r;
    };
    auto makespan = [&](std::priority_queue<Tree> q, std::vector<std::uint32_t>* owner) {
        std::vector<double> load(groups, 0);
        while (!q.empty()) {
            const auto g =
                static_cast<std::size_t>(std::min_element(load.begin(), load.end()) - load.begin());
            load[g] += q.top().first;
            if (owner) (*owner)[q.top().second] = static_cast<std::uint32_t>(g);
            q.pop();
        }
        return *std::max_element(load.begin(), load.end());
    };
    constexpr int kSplitsPast = 64;
    auto q = roots();
    double top = 0, rest = std::accumulate(work.begin(), work.end(), 0.0);
    std::size_t best_splits = 0, splits = 0;
    double best = makespan(q, nullptr);
    for (int past = 0; !q.empty() && past < kSplitsPast; ++splits) {
        if (q.top().first * static_cast<double>(groups) <= rest) ++past;
        const auto r = open(q);
        top += work[r], rest -= work[r];
        if (past == 0 && q.size() > 0 && q.top().first * static_cast<double>(groups) > rest)
            continue;  // the largest subtree is still more than a share: no assignment fits
        if (const double t = top + makespan(q, nullptr); t < best)
            best = t, best_splits = splits + 1;
    }
    // That assignment again, and every column under a subtree root to the root's group.
    auto result = std::make_unique<Split>();
    result->groups.resize(groups);
    result->group_work.assign(groups, 0);
    q = roots();
    std::vector<std::uint32_t> owner(n, kNone);
    for (std::size_t i = 0; i < best_splits; ++i) result->top.push_back(open(q));
    makespan(q, &owner);
    for (std::uint32_t j = n; j-- > 0;)  // parents first
        if (owner[j] == kNone && parent[j] != kNone && owner[parent[j]] != kNone)
            owner[j] = owner[parent[j]];
    for (std::uint32_t j = 0; j < n; ++j)
        if (owner[j] != kNone) {
            result->groups[owner[j]].push_back(j);
            result->group_work[owner[j]] += work[j];
        }
    std::sort(result->top.begin(), result->top.end());
    for (const auto j : result->top) result->top_work += work[j];
    result->group_of.assign(n, static_cast<std::uint32_t>(groups));
    result->l_top_start.assign(n, 0);
    for (std::uint32_t j = 0; j < n; ++j)
        if (owner[j] != kNone) {
            result->group_of[j] = owner[j];
            auto q = m_l_start[j];
            while (q < m_l_start[j + 1] && owner[m_l_row[q]] == owner[j]) ++q;
            result->l_top_start[j] = q;
        }
    result->top_u.resize(groups);
    result->top_a.resize(groups);
    for (const auto j : result->top) {
        for (auto p = m_u_start[j]; p < m_u_start[j + 1]; ++p)
            if (const auto g = owner[m_u_row[p]]; g != kNone) result->top_u[g].push_back(p);
        for (auto p = m_a_start[j]; p < m_a_start[j + 1]; ++p)
            if (const auto g = owner[m_a_row[p]]; g != kNone) result->top_a[g].push_back(p);
    }
    result->lead.assign(result->top.size(), static_cast<std::uint32_t>(groups));
    result->lead_end.resize(result->top.size());
    result->lead_u.resize(groups);
    result->lead_l.resize(groups);
    result->lead_pivot.resize(groups);
    for (std::size_t i = 0; i < result->top.size(); ++i) {
        const auto j = result->top[i];
        auto p = m_u_start[j];
        const auto g = p < m_u_start[j + 1] ? owner[m_u_row[p]] : kNone;
        while (g != kNone && p < m_u_start[j + 1] && owner[m_u_row[p]] == g) ++p;
        result->lead_end[i] = p;
        if (g == kNone) continue;
        result->lead[i] = g;
        for (auto q = m_u_start[j]; q < m_u_start[j + 1]; ++q)
            if (owner[m_u_row[q]] == kNone) result->lead_u[g].push_back(q);
        for (auto q = m_l_start[j]; q < m_l_start[j + 1]; ++q) result->lead_l[g].push_back(q);
        result->lead_pivot[g].push_back(j);
    }
    kept = std::move(result);
    return *kept;
}

namespace {

// Entries at or above this are far from a double's floor (and from its subnormals).
constexpr double kFloor = 1e-290;

// f(first, last) for each run [first, last) of consecutive columns in `columns` (increasing):
// one place of a column-ordered array to exchange.
template <class F>
void for_each_run(const std::vector<std::uint32_t>& columns, F f) {
    for (std::size_t i = 0, end; i < columns.size(); i = end) {
        for (end = i + 1; end < columns.size() && columns[end] == columns[end - 1] + 1;) ++end;
        f(columns[i], columns[end - 1] + 1);
    }
}

// The entries of `values` that each group makes at scattered places for the others (`at[g]`;
// this process makes group `me`'s), packed for Team::share: one place per group, put back after.
template <typename T>
class Packed {
  public:
    Packed(const std::vector<std::vector<std::uint32_t>>& at, const std::vector<T>& values,
           std::size_t me)
        : m_at(at), m_me(me), m_packed(at.size()) {
        for (std::size_t g = 0; g < at.size(); ++g) m_packed[g].resize(at[g].size());
        for (std::size_t i = 0; i < at[me].size(); ++i) m_packed[me][i] = values[at[me][i]];
    }
    void add_to(std::vector<std::vector<Team::Span>>& from) {
        for (std::size_t g = 0; g < m_packed.size(); ++g)
            if (!m_packed[g].empty())
                from[g].push_back({m_packed[g].data(), m_packed[g].size() * sizeof(T)});
    }
    void unpack(std::vector<T>& values) const {
        for (std::size_t g = 0; g < m_packed.size(); ++g)
            if (g != m_me)
                for (std::size_t i = 0; i < m_packed[g].size(); ++i)
                    values[m_at[g][i]] = m_packed[g][i];
    }

  private:
    const std::vector<std::vector<std::uint32_t>>& m_at;
    std::size_t m_me;
    std::vector<std::vector<T>> m_packed;
};

}  // namespace

// Left-looking LU without pivoting on the fixed pattern: column j of A scattered into x, then
// each U(k, j), k < j in increasing order, is final and subtracts k's column of L. Every entry
// of x that the updates touch is in the pattern, so x is cleared over it. A column reads only
// the columns of its subtree (FactorPattern::split), so the groups of a split are made at once
// (on threads, or one per process of a team and then exchanged), then the top columns.
// A top column's entries in a group's rows get updates from that group's columns only (the
// rows below a group column are its ancestors), so the group makes them too, after its own
// columns; the top then reads them and makes its rows' updates, in the same order as before.
// Most top columns' first updates (the first rows of their U column, before any top row) all
// come from one group, their lead (on the 274 x 274 grid, 208 of the 454 million multiply-adds
// of the top's rows): the lead makes those updates of the top's rows as well, and the top goes
// on from its sums. Every entry still gets the same operations in the same order: the same
// bits.
template <typename Real>
PathSums::Factorisation PathSums::factorise(const std::vector<Real>& weight, Values<Real>& v,
                                            int threads, const Team* team) const {
    const auto& pat = *m_pattern;
    const std::size_t n = pat.m_position.size();
    v.l.resize(pat.m_l_row.size());
    v.u.resize(pat.m_u_row.size());
    v.inverse_diag.resize(n);
    v.pivot.resize(n);
    auto in_range = [](Real y) { return std::abs(y) >= Real(kFloor) && std::isfinite(y); };
    // Column j's pivot and L column from x, updated by every earlier column; x all zeros
    // after; false where the pivot is not positive.
    auto pivot = [&](std::uint32_t j, std::vector<Real>& x, bool& complete) {
        const Real d = x[j];
        x[j] = 0;
        if (!(d > 0) || !std::isfinite(d)) {
            for (auto q = pat.m_l_start[j]; q < pat.m_l_start[j + 1]; ++q) x[pat.m_l_row[q]] = 0;
            return false;
        }
        const Real inv = 1 / d;
        v.inverse_diag[j] = inv;
        v.pivot[j] = d;
        complete = complete && in_range(d) && in_range(inv);
        for (auto q = pat.m_l_start[j]; q < pat.m_l_start[j + 1]; ++q) {
            const Real l = x[pat.m_l_row[q]] * inv;
            v.l[q] = l;
            x[pat.m_l_row[q]] = 0;
            complete = complete && in_range(l);
        }
        return true;
    };
    // Column j into v, x all zeros before and after; false where its pivot is not positive.
    auto column = [&](std::uint32_t j, std::vector<Real>& x, bool& complete) {
        x[j] = 1;
        for (auto p = pat.m_a_start[j]; p < pat.m_a_start[j + 1]; ++p)
            x[pat.m_a_row[p]] -= weight[pat.m_a_transition[p]];
        for (auto p = pat.m_u_start[j]; p < pat.m_u_start[j + 1]; ++p) {
            const auto k = pat.m_u_row[p];
            const Real xk = x[k];
            v.u[p] = xk;
            x[k] = 0;
            complete = complete && in_range(xk);
            if (xk == 0) continue;
            for (auto q = pat.m_l_start[k]; q < pat.m_l_start[k + 1]; ++q)
                x[pat.m_l_row[q]] -= v.l[q] * xk;
        }
        return pivot(j, x, complete);
    };
    std::vector<Real> x(n, Real(0));
    bool complete = true;
    const std::size_t groups = team ? static_cast<std::size_t>(team->size())
                                    : static_cast<std::size_t>(std::max(threads, 1));
    if (groups < 2 || n < 2) {
        for (std::uint32_t j = 0; j < n; ++j)
            if (!column(j, x, complete)) return Factorisation::not_convergent;
        return complete ? Factorisation::complete : Factorisation::incomplete;
    }
    const auto& split = pat.split(groups);
    const auto top = static_cast<std::uint32_t>(groups);  // split.group_of's mark of the top
    // Top column i's entries of U in group g's rows, into v.u; where g leads the column, its
    // lead's updates of the top's rows as well, their sums left in the column's places.
    auto group_rows = [&](std::size_t i, std::uint32_t g, std::vector<Real>& y, bool& c) {
        const auto j = split.top[i];
        const bool leads = split.lead[i] == g;
        if (leads) y[j] = 1;
        for (auto p = pat.m_a_start[j]; p < pat.m_a_start[j + 1]; ++p)
            if (const auto h = split.group_of[pat.m_a_row[p]]; h == g || (leads && h == top))
                y[pat.m_a_row[p]] -= weight[pat.m_a_transition[p]];
        for (auto p = pat.m_u_start[j]; p < pat.m_u_start[j + 1]; ++p) {
            const auto k = pat.m_u_row[p];
            if (split.group_of[k] != g) continue;
            const Real xk = y[k];
            v.u[p] = xk;
            y[k] = 0;
            c = c && in_range(xk);
            if (xk == 0) continue;
            const auto end = leads && p < split.lead_end[i] ? pat.m_l_start[k + 1]  // and the top's
                                                            : split.l_top_start[k];
            for (auto q = pat.m_l_start[k]; q < end; ++q) y[pat.m_l_row[q]] -= v.l[q] * xk;
        }
        if (!leads) return;
        for (auto p = pat.m_u_start[j]; p < pat.m_u_start[j + 1]; ++p)
            if (const auto k = pat.m_u_row[p]; split.group_of[k] == top) v.u[p] = y[k], y[k] = 0;
        for (auto q = pat.m_l_start[j]; q < pat.m_l_start[j + 1]; ++q)
            v.l[q] = y[pat.m_l_row[q]], y[pat.m_l_row[q]] = 0;
        v.pivot[j] = y[j], y[j] = 0;
    };
    // Top column i, its entries in the groups' rows made and its lead's updates of its top
    // rows: as column() for the top's rows. `arrived(k)` before a top column k is read.
    auto top_column = [&](std::size_t i, std::vector<Real>& y, bool& c, auto arrived) {
        const auto j = split.top[i];
        if (split.lead[i] == top) {
            y[j] = 1;
            for (auto p = pat.m_a_start[j]; p < pat.m_a_start[j + 1]; ++p)
                if (split.group_of[pat.m_a_row[p]] == top)
                    y[pat.m_a_row[p]] -= weight[pat.m_a_transition[p]];
        } else {  // from where its lead left it
            y[j] = v.pivot[j];
            for (auto p = pat.m_u_start[j]; p < pat.m_u_start[j + 1]; ++p)
                if (const auto k = pat.m_u_row[p]; split.group_of[k] == top) y[k] = v.u[p];
            for (auto q = pat.m_l_start[j]; q < pat.m_l_start[j + 1]; ++q)
                y[pat.m_l_row[q]] = v.l[q];
        }
        for (auto p = split.lead_end[i]; p < pat.m_u_start[j + 1]; ++p) {
            const auto k = pat.m_u_row[p];
            auto first = pat.m_l_start[k];
            Real xk;
            if (split.group_of[k] == top) {
                arrived(k);
                xk = y[k];
                v.u[p] = xk;
                y[k] = 0;
                c = c && in_range(xk);
            } else {
                xk = v.u[p];
                first = split.l_top_start[k];
            }
            if (xk == 0) continue;
            for (auto q = first; q < pat.m_l_start[k + 1]; ++q) y[pat.m_l_row[q]] -= v.l[q] * xk;
        }
        return pivot(j, y, c);
    };
    enum : int { kComplete, kIncomplete, kNotConvergent };
    std::vector<int> verdict(groups, kComplete);
    auto make = [&](std::size_t g, std::vector<Real>& y) {
        bool c = true;
        for (const auto j : split.groups[g])
            if (!column(j, y, c)) {
                verdict[g] = kNotConvergent;
                return;
            }
        for (std::size_t i = 0; i < split.top.size(); ++i)
            group_rows(i, static_cast<std::uint32_t>(g), y, c);
        verdict[g] = c ? kComplete : kIncomplete;
    };
    if (team) {
        // this process's group, then every group's columns, its entries of the top's columns
        // (packed) and its verdict to every process: each run of consecutive columns is one
        // place in each of the four arrays
        const auto me = static_cast<std::size_t>(team->rank());
        make(me, x);
        Packed top_u(split.top_u, v.u, me), lead_u(split.lead_u, v.u, me),
            lead_l(split.lead_l, v.l, me), lead_pivot(split.lead_pivot, v.pivot, me);
        std::vector<std::vector<Team::Span>> from(groups);
        for (auto* packed : {&top_u, &lead_u, &lead_l, &lead_pivot}) packed->add_to(from);
        for (std::size_t g = 0; g < groups; ++g) {
            from[g].push_back({&verdict[g], sizeof(int)});
            for_each_run(split.groups[g], [&](std::uint32_t first, std::uint32_t last) {
                auto place = [&](std::vector<Real>& values, std::size_t from_entry,
                                 std::size_t to_entry) {
                    if (to_entry > from_entry)
                        from[g].push_back(
                            {values.data() + from_entry, (to_entry - from_entry) * sizeof(Real)});
                };
                place(v.u, pat.m_u_start[first], pat.m_u_start[last]);
                place(v.l, pat.m_l_start[first], pat.m_l_start[last]);
                place(v.pivot, first, last);
                place(v.inverse_diag, first, last);
            });
        }
        team->share(from);
        top_u.unpack(v.u);
        lead_u.unpack(v.u);
        lead_l.unpack(v.l);
        lead_pivot.unpack(v.pivot);
    } else {
        const int on = static_cast<int>(groups);  // one thread per group
#pragma omp parallel num_threads(on)
        {
            std::vector<Real> y(n, Real(0));
#pragma omp for schedule(static, 1)
            for (std::size_t g = 0; g < groups; ++g) make(g, y);
        }
    }
    for (const auto c : verdict) {
        if (c == kNotConvergent) return Factorisation::not_convergent;
        complete = complete && c == kComplete;
    }
    if (!team) {
        for (std::size_t i = 0; i < split.top.size(); ++i)
            if (!top_column(i, x, complete, [](std::uint32_t) {}))
                return Factorisation::not_convergent;
        return complete ? Factorisation::complete : Factorisation::incomplete;
    }
    // With a team, the top in turns: top column i on process i mod N, sent to all as soon as
    // it is made (its U and L columns, pivot and inverse, after a flag: made and complete,
    // made, or not made). A column waits for an earlier top column only where it reads it,
    // and the one just before it is mostly its last update, so the processes make their
    // columns at the same time. Once a pivot is not positive, the processes send the rest of
    // their columns unmade, and every process takes every column before it ends.
    const auto& cols = split.top;
    const std::size_t processes = groups, me = static_cast<std::size_t>(team->rank());
    // f(values, first, count) for each part of top column j's message after its flag: its U
    // entries in the top's rows, each run of them (those in the groups' rows every process has
    // from the groups' exchange: on the 274 x 274 grid 70 % of the top columns' U), then its
    // L column, pivot and inverse
    auto parts = [&](std::uint32_t j, auto f) {
        for (auto p = pat.m_u_start[j], end = pat.m_u_start[j + 1]; p < end;) {
            if (split.group_of[pat.m_u_row[p]] != top) {
                ++p;
                continue;
            }
            auto last = p + 1;
            while (last < end && split.group_of[pat.m_u_row[last]] == top) ++last;
            f(v.u, p, last - p);
            p = last;
        }
        f(v.l, pat.m_l_start[j], pat.m_l_start[j + 1] - pat.m_l_start[j]);
        f(v.pivot, j, 1);
        f(v.inverse_diag, j, 1);
    };
    // each top column's message size in Reals, counted once: parts() walks the U column
    std::vector<std::size_t> message_size(cols.size(), 1);
    for (std::size_t i = 0; i < cols.size(); ++i)
        parts(cols[i],
              [&](const auto&, std::size_t, std::size_t count) { message_size[i] += count; });
    auto size_of = [&](std::size_t i) { return message_size[i]; };
    auto as_bytes = [](Real* at, std::size_t reals) {
        return std::span<std::byte>(reinterpret_cast<std::byte*>(at), reals * sizeof(Real));
    };
    constexpr Real kUnmade = 0, kMade = 1, kMadeComplete = 2;
    bool failed = false;
    std::vector<Real> message;
    auto receive = [&](std::size_t i) {
        const auto j = cols[i];
        message.resize(size_of(i));
        team->take(static_cast<int>(i % processes), as_bytes(message.data(), message.size()));
        failed = failed || message[0] == kUnmade;
        complete = complete && message[0] == kMadeComplete;
        const Real* at = message.data() + 1;
        parts(j, [&](std::vector<Real>& values, std::size_t first, std::size_t count) {
            std::copy(at, at + count, values.begin() + static_cast<std::ptrdiff_t>(first));
            at += count;
        });
    };
    // the next top column each process sends; for process r, i = r, r + N, ...
    std::vector<std::size_t> next(processes);
    std::iota(next.begin(), next.end(), std::size_t{0});
    auto until = [&](std::size_t i) {  // every column up to i of i's process taken
        auto& at = next[i % processes];
        for (; at <= i; at += processes) receive(at);
    };
    std::size_t mine = 0;
    for (std::size_t i = me; i < cols.size(); i += processes) mine += size_of(i);
    std::vector<Real> sent(mine);  // kept until settle()
    Real* out = sent.data();
    for (std::size_t i = me; i < cols.size(); i += processes) {
        const auto j = cols[i];
        bool c = true;
        // a column made from an unmade one (found while making it) is unmade too
        if (!failed && !top_column(i, x, c, [&](std::uint32_t k) {
                const auto at = static_cast<std::size_t>(
                    std::lower_bound(cols.begin(), cols.end(), k) - cols.begin());
                if (at % processes != me) until(at);
            }))
            failed = true;
        complete = complete && c;
        out[0] = failed ? kUnmade : c ? kMadeComplete : kMade;
        Real* at = out + 1;
        parts(j, [&](const std::vector<Real>& values, std::size_t first, std::size_t count) {
            const auto from = values.begin() + static_cast<std::ptrdiff_t>(first);
            at = std::copy(from, from + static_cast<std::ptrdiff_t>(count), at);
        });
        team->post(as_bytes(out, size_of(i)));
        out += size_of(i);
    }
    for (std::size_t r = 0; r < processes; ++r)
        if (r != me)
            for (auto& at = next[r]; at < cols.size(); at += processes) receive(at);
    team->settle();
    if (failed) return Factorisation::not_convergent;
    return complete ? Factorisation::complete : Factorisation::incomplete;
}

PathSums::PathSums(const graph::RoadGraph& graph, const Eigen::VectorXd& edge_cost,
                   const Eigen::VectorXd& transition_cost, const std::vector<char>* active)
    : PathSums(std::make_shared<const FactorPattern>(graph, active), edge_cost, transition_cost) {}

PathSums::PathSums(std::shared_ptr<const FactorPattern> pattern, const Eigen::VectorXd& edge_cost,
                   const Eigen::VectorXd& transition_cost, int threads, const Team* team)
    : m_pattern(std::move(pattern)) {
    if ((edge_cost.array() < 0).any() || (transition_cost.array() < 0).any())
        throw std::invalid_argument("negative costs: weights must keep every cost >= 0");
    const auto& graph = m_pattern->graph();
    const std::size_t nt = graph.num_transitions();
    const auto targets = graph.transition_targets();
    using Real = long double;
    m_weight.assign(nt, Real(0));
    if (team && team->size() < 2) team = nullptr;
    // x87's exp is slow: on Porto this loop takes about as long as the factorisation. With a
    // team, each process makes an equal share of the transitions and all are exchanged.
    const auto processes = static_cast<std::size_t>(team ? team->size() : 1);
    const auto me = static_cast<std::size_t>(team ? team->rank() : 0);
    auto first = [&](std::size_t r) { return nt * r / processes; };
#pragma omp parallel for num_threads(std::max(threads, 1)) schedule(static)
    for (std::size_t t = first(me); t < first(me + 1); ++t)
        if (m_pattern->m_active_moves[t])
            m_weight[t] = std::exp(-(static_cast<Real>(transition_cost[t]) +
                                     static_cast<Real>(edge_cost[targets[t]])));
    if (team) {
        std::vector<std::vector<Team::Span>> from(processes);
        for (std::size_t r = 0; r < processes; ++r)
            from[r] = {{m_weight.data() + first(r), (first(r + 1) - first(r)) * sizeof(Real)}};
        team->share(from);
    }

    // Doubles: four times faster than x87's long doubles, and exact whenever no weight and no
    // factor entry comes near the double range's floor (a fill entry is a sum of same-signed
    // terms, so what a double loses is only what falls below 1e-308). Where one does (the fill
    // between far edges of a large network, a weight vector far out), the double factors are
    // incomplete: still exact for every trip whose Z stays far above the lost entries (see
    // likelihood.cpp), and the long double ones are made on first need (long_values()). A
    // pivot that is not positive in doubles is checked in long double, which may still find it
    // positive at the edge of the convergent region (the verdict is then long double's).
    m_weight_double.assign(m_weight.begin(), m_weight.end());
    const bool weights_in_range =
        std::all_of(m_weight.begin(), m_weight.end(), [](Real w) { return w == 0 || w >= kFloor; });
    auto outcome = factorise(m_weight_double, m_double, threads, team);
    if (outcome == Factorisation::not_convergent) {
        if (factorise(m_weight, m_long, threads, team) == Factorisation::not_convergent) return;
        std::call_once(m_long_once, [] {});  // made
        assign(m_double, m_long);
        auto in_range = [](const std::vector<double>& values) {
            return std::all_of(values.begin(), values.end(),
                               [](double y) { return std::abs(y) >= kFloor; });
        };
        outcome = in_range(m_double.l) && in_range(m_double.u) ? Factorisation::complete
                                                               : Factorisation::incomplete;
    }
    m_convergent = true;
    m_double_complete = weights_in_range && outcome == Factorisation::complete;
    u_by_rows();
}

const PathSums::Values<long double>& PathSums::long_values() const {
    std::call_once(m_long_once, [this] {
        // doubles found every pivot positive; long double, more exact, could only disagree at
        // the very edge of the convergent region, where the doubles are kept
        if (m_double_complete || factorise(m_weight, m_long) == Factorisation::not_convergent)
            assign(m_long, m_double);
    });
    return m_long;
}

void PathSums::u_by_rows() {
    const auto& entry = m_pattern->m_ur_entry;
    m_u_by_rows.resize(entry.size());
    for (std::size_t at = 0; at < entry.size(); ++at) m_u_by_rows[at] = m_double.u[entry[at]];
}

void FactorSeeds::add(const FactorSeeds& other) {
    auto sum = [](std::vector<double>& to, const std::vector<double>& from) {
        for (std::size_t i = 0; i < to.size(); ++i) to[i] += from[i];
    };
    sum(l, other.l), sum(u, other.u), sum(pivot, other.pivot);
}

void Team::share(std::span<const std::vector<Span>> from) const {
    std::vector<std::vector<std::vector<Span>>> each(from.size());
    for (std::size_t r = 0; r < from.size(); ++r) {
        each[r].resize(from.size(), from[r]);
        each[r][r].clear();
    }
    exchange(each);
}

FactorSeeds PathSums::zero_seeds() const {
    return {std::vector<double>(m_double.l.size(), 0.0),
            std::vector<double>(m_u_by_rows.size(), 0.0),
            std::vector<double>(m_double.pivot.size(), 0.0)};
}

namespace {

constexpr std::uint32_t kNone = ~std::uint32_t{0};
// Columns solved together over the union of what their first edges reach in one factor:
// rows are positions in increasing order, values rows x width, row by row (columns past the
// block's own stay zero).
struct SolveBlock {
    std::size_t width = 0;
    std::vector<std::uint32_t> rows;
    std::vector<double> values;
    void reset(std::vector<std::uint32_t> positions, std::size_t w) {
        rows = std::move(positions), width = w;
        values.assign(rows.size() * width, 0.0);
    }
    double* row(std::size_t i) { return values.data() + i * width; }
    const double* row(std::size_t i) const { return values.data() + i * width; }
};

// Per thread: marks for the reach searches and each position's row in the block at hand.
struct JointWork {
    std::vector<std::uint32_t> mark, stack, slot;
    std::uint32_t stamp = 0;
    void size_for(std::size_t n) {
        if (slot.size() == n) return;
        mark.assign(n, 0), slot.assign(n, kNone);
        stamp = 0;
    }
    // The positions reachable from any of `from` through the compressed lists (start, next),
    // sorted: the order in which solves that start there may visit them.
    std::vector<std::uint32_t> reach(std::span<const std::uint32_t> from,
                                     const std::vector<std::uint32_t>& start,
                                     const std::vector<std::uint32_t>& next) {
        if (++stamp == 0) std::fill(mark.begin(), mark.end(), 0), stamp = 1;
        std::vector<std::uint32_t> out;
        stack.clear();
        for (const auto f : from)
            if (mark[f] != stamp) mark[f] = stamp, stack.push_back(f);
        while (!stack.empty()) {
            const auto i = stack.back();
            stack.pop_back();
            out.push_back(i);
            for (auto p = start[i]; p < start[i + 1]; ++p)
                if (const auto r = next[p]; mark[r] != stamp) mark[r] = stamp, stack.push_back(r);
        }
        std::sort(out.begin(), out.end());
        return out;
    }
    void map(const SolveBlock& b) {
        for (std::size_t i = 0; i < b.rows.size(); ++i)
            slot[b.rows[i]] = static_cast<std::uint32_t>(i);
    }
    void unmap(const SolveBlock& b) {
        for (const auto r : b.rows) slot[r] = kNone;
    }
};

// The sweeps in the AVX2 build where the processor has it (triangular_solves.hpp).
void joint_forward(const JointSweep& s, double* x) {
    has_avx2() ? avx2::joint_forward(s, x) : baseline::joint_forward(s, x);
}
void joint_backward(const JointSweep& s, const double* forward, double* back, double* seeds,
                    double* pivot_seeds) {
    has_avx2() ? avx2::joint_backward(s, forward, back, seeds, pivot_seeds)
               : baseline::joint_backward(s, forward, back, seeds, pivot_seeds);
}

// Calls f(i, r) for every position that a block whose rows `slot` maps holds and b holds too
// (a.rows[i] == b.rows[r]), in b's order.
template <typename F>
void for_common_rows(const std::vector<std::uint32_t>& slot, const SolveBlock& b, F f) {
    for (std::size_t r = 0; r < b.rows.size(); ++r)
        if (const auto i = slot[b.rows[r]]; i != kNone) f(std::size_t{i}, r);
}

}  // namespace

std::size_t PathSums::joint_width() const {
    // Nested dissection puts the edges of one part next to each other, and they share the
    // separators above them: wide blocks. COLAMD's neighbours in position reach far apart.
    return m_pattern->m_ordering == FactorPattern::Ordering::nested_dissection ? kWideJoint
                                                                               : kNarrowJoint;
}

std::vector<std::uint32_t> PathSums::joint_lanes(std::span<const graph::EdgeIndex> destinations,
                                                 std::size_t lanes) const {
    const auto& position = m_pattern->m_position;
    std::vector<std::uint32_t> by_position(destinations.size());
    std::iota(by_position.begin(), by_position.end(), 0);
    std::sort(by_position.begin(), by_position.end(), [&](auto a, auto b) {
        return position[destinations[a].value()] < position[destinations[b].value()];
    });
    std::vector<std::uint32_t> lane(destinations.size());
    const std::size_t w = joint_width(), n = by_position.size();
    // Wide runs: each lane as many whole runs, dealt out in turn, and the rest cut into one
    // piece per lane of nearly equal size, the lanes' last blocks, which add_log_partitions
    // solves half as wide where they fit. Where there were an odd number of runs, one lane had
    // a whole block more than another (8 % more work on the 274 x 274 grid).
    const std::size_t whole = w == kWideJoint ? n / (w * lanes) * w * lanes : n;
    for (std::size_t i = 0; i < whole; ++i)
        lane[by_position[i]] = static_cast<std::uint32_t>(i / w % lanes);
    for (std::size_t i = whole; i < n; ++i)
        lane[by_position[i]] = static_cast<std::uint32_t>((i - whole) * lanes / (n - whole));
    return lane;
}

// With P (I - M) P^T = L U, G(o, d) = e_o^T U^-1 L^-1 e_d = w . v for v = L^-1 e_d (nonzero
// only where d's position reaches through L's columns) and w = U^-T e_o (where o's reaches
// through U's rows). The derivatives come from the same solves backwards: for
// phi = sum of lambda_o log(w_o . v), with v_bar = sum lambda_o w_o / a_o and
// w_bar_o = lambda_o v / a_o,
//   d phi / d L(q, k) = -g_q v_k,        g = L^-T v_bar    (on d's reach only),
//   d phi / d U(j, i) = -w_j h_i,        h = U^-1 w_bar    (on o's reach only),
// and the same for U's pivots (i = j). Origins carry lambda = c_o, d itself -N_d.
//
// The solves run in blocks of W columns (kWideJoint or kNarrowJoint, triangular_solves.hpp):
// destinations sorted by position (their L columns and their own U columns, for G(d, d),
// together), and all origins sorted by position apart from them, so that each block's columns
// reach nearly the same positions (for nested dissection, the same separators). The origins'
// blocks find their destinations' v at the positions both reach, where alone G(o, d) and the
// derivatives need it. Every block's forward values come first, so that a destination one of
// whose values fails is left out (lambda = 0) before any seed is added.
std::vector<std::optional<double>> PathSums::add_log_partitions(
    std::span<const JointDestination> dests, double shift, double safe, FactorSeeds& seeds) const {
    const auto& p = *m_pattern;
    thread_local JointWork work;
    auto& k = work;
    k.size_for(p.m_position.size());
    const auto& l = m_double.l;
    const auto& u = m_u_by_rows;
    const auto& inv = m_double.inverse_diag;
    const double half = std::sqrt(shift);
    const std::size_t nd = dests.size();
    const std::size_t W = joint_width();
    // A block of half the wide width or fewer columns (a lane's last) is solved half as wide:
    // what its fewer columns reach costs less, and their values are the same to the bit.
    auto width_for = [&](std::size_t columns) {
        return W == kWideJoint && columns <= kHalfWideJoint ? kHalfWideJoint : W;
    };
    auto position = [&](std::uint32_t edge) { return p.m_position[edge]; };
    // A block of solves from the given first positions, one column each.
    auto solve_from = [&](std::span<const std::uint32_t> starts, bool lower, SolveBlock& b) {
        b.reset(k.reach(starts, lower ? p.m_l_start : p.m_ur_start, lower ? p.m_l_row : p.m_ur_col),
                width_for(starts.size()));
        k.map(b);
        for (std::size_t c = 0; c < starts.size(); ++c) b.row(k.slot[starts[c]])[c] = half;
        if (lower)
            joint_forward({b.width, b.rows, k.slot.data(), p.m_l_start, p.m_l_row, l, nullptr},
                          b.values.data());
        else
            joint_forward({b.width, b.rows, k.slot.data(), p.m_ur_start, p.m_ur_col, u, &inv},
                          b.values.data());
        k.unmap(b);
    };

    // Destinations in blocks by position: v = half L^-1 e_d and w_d = half U^-T e_d.
    std::vector<std::uint32_t> by_position(nd);
    for (std::size_t d = 0; d < nd; ++d) by_position[d] = static_cast<std::uint32_t>(d);
    std::stable_sort(by_position.begin(), by_position.end(), [&](auto a, auto b) {
        return position(dests[a].edge.value()) < position(dests[b].edge.value());
    });
    struct DestBlock {
        std::vector<std::uint32_t> members;  // destinations, one column each
        SolveBlock v, w, v_bar;
    };
    std::vector<DestBlock> blocks((nd + W - 1) / W);
    std::vector<std::uint32_t> block_of(nd), column_of(nd);
    std::vector<double> a_dd(nd, 0.0);  // shift G(d, d)
    std::vector<std::uint32_t> starts;
    for (std::size_t b = 0; b < blocks.size(); ++b) {
        auto& blk = blocks[b];
        const auto first = by_position.begin() + static_cast<std::ptrdiff_t>(b * W);
        blk.members.assign(first, first + static_cast<std::ptrdiff_t>(std::min(W, nd - b * W)));
        starts.clear();
        for (std::size_t c = 0; c < blk.members.size(); ++c) {
            block_of[blk.members[c]] = static_cast<std::uint32_t>(b);
            column_of[blk.members[c]] = static_cast<std::uint32_t>(c);
            starts.push_back(position(dests[blk.members[c]].edge.value()));
        }
        solve_from(starts, true, blk.v);
        solve_from(starts, false, blk.w);
        k.map(blk.w);
        for_common_rows(k.slot, blk.v, [&](std::size_t i, std::size_t r) {
            for (std::size_t c = 0; c < blk.members.size(); ++c)
                a_dd[blk.members[c]] += blk.w.row(i)[c] * blk.v.row(r)[c];
        });
        k.unmap(blk.w);
        blk.v_bar.reset(blk.v.rows, blk.v.width);
    }

    // Origins in blocks by position: w_o = half U^-T e_o, and shift G(o, d) = w_o . v of its
    // destination, from v at the block's rows (zero where v is). Columns are numbered in
    // destination and origin order; `by_origin` lists them by their origin's position.
    struct Column {
        std::uint32_t dest, origin;  // the destination, its origin's index in dests[dest]
    };
    std::vector<Column> columns;
    for (std::size_t d = 0; d < nd; ++d)
        for (std::size_t i = 0; i < dests[d].origins.size(); ++i)
            columns.push_back({static_cast<std::uint32_t>(d), static_cast<std::uint32_t>(i)});
    auto origin_position = [&](std::uint32_t c) {
        return position(dests[columns[c].dest].origins[columns[c].origin].first);
    };
    std::vector<std::uint32_t> by_origin(columns.size());
    for (std::size_t c = 0; c < columns.size(); ++c) by_origin[c] = static_cast<std::uint32_t>(c);
    std::stable_sort(by_origin.begin(), by_origin.end(),
                     [&](auto a, auto b) { return origin_position(a) < origin_position(b); });
    std::vector<SolveBlock> origin_blocks((columns.size() + W - 1) / W);
    auto block_columns = [&](std::size_t ob) { return std::min(W, columns.size() - ob * W); };
    auto column_at = [&](std::size_t ob, std::size_t c) { return by_origin[ob * W + c]; };
    // With the origin block's rows mapped. Made again for the backward sweep rather than kept:
    // it costs a pass over the destinations' rows, and keeping it would double the origin
    // blocks' memory.
    auto destination_v = [&](std::size_t ob, SolveBlock& out) {
        const auto& w = origin_blocks[ob];
        out.reset(w.rows, w.width);
        for (std::size_t c = 0; c < block_columns(ob); ++c) {
            const auto d = columns[column_at(ob, c)].dest;
            const auto& v = blocks[block_of[d]].v;
            const auto cd = column_of[d];
            for_common_rows(k.slot, v,
                            [&](std::size_t i, std::size_t r) { out.row(i)[c] = v.row(r)[cd]; });
        }
    };
    std::vector<double> a_o(columns.size(), 0.0);
    SolveBlock h;  // the destinations' v at an origin block's rows, then its backward values
    for (std::size_t ob = 0; ob < origin_blocks.size(); ++ob) {
        auto& w = origin_blocks[ob];
        starts.clear();
        for (std::size_t c = 0; c < block_columns(ob); ++c)
            starts.push_back(origin_position(column_at(ob, c)));
        solve_from(starts, false, w);
        k.map(w);
        destination_v(ob, h);
        k.unmap(w);
        for (std::size_t i = 0; i < w.rows.size(); ++i)
            for (std::size_t c = 0; c < block_columns(ob); ++c)
                a_o[column_at(ob, c)] += w.row(i)[c] * h.row(i)[c];
    }

    // sum_i c_i log Z(o_i, d) per destination that all its origins allow
    std::vector<std::optional<double>> out(nd);
    for (std::size_t d = 0; d < nd; ++d)
        if (a_dd[d] >= shift && std::isfinite(a_dd[d])) out[d] = 0.0;
    for (std::size_t c = 0; c < columns.size(); ++c)
        if (!(a_o[c] > safe) || !std::isfinite(a_o[c])) out[columns[c].dest].reset();
    std::vector<double> trips(nd, 0.0);
    for (std::size_t c = 0; c < columns.size(); ++c) {  // in each destination's origin order
        const auto [d, i] = columns[c];
        if (!out[d]) continue;
        // log Z from the ratio where it is a normal double: the two logs apart are each about
        // log(shift) = 552 and their difference would keep two digits fewer
        const double z = a_o[c] / a_dd[d];
        const double count = dests[d].origins[i].second;
        *out[d] += count * (z >= 1e-300 ? std::log(z) : std::log(a_o[c]) - std::log(a_dd[d]));
        trips[d] += count;
    }

    // Backwards, origins first: h = U^-1 (lambda v) over each origin block (its U seeds), and
    // v_bar += lambda w_o where the destination's v is
    for (std::size_t ob = 0; ob < origin_blocks.size(); ++ob) {
        auto& w = origin_blocks[ob];
        std::vector<double> lambda(w.width, 0.0);
        for (std::size_t c = 0; c < block_columns(ob); ++c)
            if (const auto [d, i] = columns[column_at(ob, c)]; out[d])
                lambda[c] = dests[d].origins[i].second / a_o[column_at(ob, c)];
        k.map(w);
        destination_v(ob, h);
        for (std::size_t i = 0; i < h.rows.size(); ++i)
            for (std::size_t c = 0; c < w.width; ++c) h.row(i)[c] *= lambda[c];
        joint_backward({w.width, w.rows, k.slot.data(), p.m_ur_start, p.m_ur_col, u, &inv},
                       w.values.data(), h.values.data(), seeds.u.data(), seeds.pivot.data());
        for (std::size_t c = 0; c < block_columns(ob); ++c) {
            const auto d = columns[column_at(ob, c)].dest;
            auto& v_bar = blocks[block_of[d]].v_bar;
            const auto cd = column_of[d];
            for_common_rows(k.slot, v_bar, [&](std::size_t i, std::size_t r) {
                v_bar.row(r)[cd] += lambda[c] * w.row(i)[c];
            });
        }
        k.unmap(w);
        w = {};
    }
    // then the destinations: their own U columns (lambda = -N_d / G(d, d)), and g = L^-T v_bar
    // (their L seeds)
    for (auto& blk : blocks) {
        const std::size_t width = blk.v.width;
        std::vector<double> lambda(width, 0.0);
        for (std::size_t c = 0; c < blk.members.size(); ++c)
            if (const auto d = blk.members[c]; out[d]) lambda[c] = -trips[d] / a_dd[d];
        h.reset(blk.w.rows, width);
        k.map(blk.w);
        for_common_rows(k.slot, blk.v, [&](std::size_t i, std::size_t r) {
            for (std::size_t c = 0; c < width; ++c) h.row(i)[c] = lambda[c] * blk.v.row(r)[c];
        });
        joint_backward({width, blk.w.rows, k.slot.data(), p.m_ur_start, p.m_ur_col, u, &inv},
                       blk.w.values.data(), h.values.data(), seeds.u.data(), seeds.pivot.data());
        for_common_rows(k.slot, blk.v_bar, [&](std::size_t i, std::size_t r) {
            for (std::size_t c = 0; c < width; ++c)
                blk.v_bar.row(r)[c] += lambda[c] * blk.w.row(i)[c];
        });
        k.unmap(blk.w);
        k.map(blk.v);
        joint_backward({width, blk.v.rows, k.slot.data(), p.m_l_start, p.m_l_row, l, nullptr},
                       blk.v.values.data(), blk.v_bar.values.data(), seeds.l.data(), nullptr);
        k.unmap(blk.v);
        blk = {};
    }
    return out;
}

// A group column's L rows are its ancestors, so its group's and the top's, and a top column's
// the top's; a row's U entries are in its ancestors' columns, so the same. Past these, the
// reverse pass of a group's process reads no seeds (move_counts).
std::vector<PathSums::SeedRun> PathSums::seed_runs(std::size_t process,
                                                   std::size_t processes) const {
    const auto& p = *m_pattern;
    const auto& split = p.split(processes);
    std::vector<std::uint32_t> columns;
    std::merge(split.groups[process].begin(), split.groups[process].end(), split.top.begin(),
               split.top.end(), std::back_inserter(columns));
    std::vector<SeedRun> out;
    auto run = [&](std::vector<double> FactorSeeds::*array, std::size_t from, std::size_t to) {
        if (to > from) out.push_back({array, from, to - from});
    };
    for_each_run(columns, [&](std::uint32_t first, std::uint32_t last) {
        run(&FactorSeeds::l, p.m_l_start[first], p.m_l_start[last]);
        run(&FactorSeeds::u, p.m_ur_start[first], p.m_ur_start[last]);
        run(&FactorSeeds::pivot, first, last);
    });
    return out;
}

// The numeric LU (factorise) run backwards, column by column from the last: every quantity of
// column j's forward pass is known from the factors (x's final rows are L(:, j) U(j, j), the
// rows read as U(:, j) are U's entries), so nothing of the forward pass is stored. Column j
// adds to the seeds of the columns it read (the rows of U(:, j)), all in its subtree, and only
// ancestors add to a column's: so the top columns come first, then each group of the split
// on its own (on threads, or one per process of a team, each making the top itself). Every
// column's seeds still get the same terms in the same order (its ancestors, the last first),
// so the counts are one thread's to the bit.
// A top column's pass over a group's rows of U reads the top's rows of x_bar but never writes
// them (a group column's L rows are its group's and the top's, and it adds only to its own
// row), and the top's rows of x_bar are final before any group row is reached (they are all
// above it). So the top makes its columns for its own rows only and keeps their x_bar; each
// group then makes the top columns' passes over its rows from those, before its own columns.
void PathSums::move_counts(FactorSeeds seeds, std::vector<double>& out, int threads,
                           const Team* team) const {
    const auto& p = *m_pattern;
    const std::size_t n = p.m_position.size();
    const auto& l = m_double.l;
    const auto& u = m_double.u;
    std::vector<double> l_bar = std::move(seeds.l), u_bar(u.size());
    for (std::size_t at = 0; at < p.m_ur_entry.size(); ++at) u_bar[p.m_ur_entry[at]] = seeds.u[at];
    // each entry of A's columns (-m(t) at each move's row): its count, in A's order
    std::vector<double> by_entry(p.m_a_row.size(), 0.0);
    // L(:, j) = x inv over the rows below j: x_r = L(r, j) pivot
    auto seed = [&](std::size_t j, std::vector<double>& x_bar) {
        const double inv = m_double.inverse_diag[j];
        double pivot_bar = seeds.pivot[j], s = 0;
        for (auto q = p.m_l_start[j]; q < p.m_l_start[j + 1]; ++q) {
            x_bar[p.m_l_row[q]] += l_bar[q] * inv;
            s += l_bar[q] * l[q];
        }
        pivot_bar -= s * inv;
        x_bar[j] += pivot_bar;
    };
    // U(k, j) = u[e] read from x, then k's column of L subtracted
    auto undo = [&](std::uint32_t e, std::vector<double>& x_bar) {
        const auto kk = p.m_u_row[e];
        const double ukj = u[e];
        double acc = u_bar[e];
        for (auto q = p.m_l_start[kk]; q < p.m_l_start[kk + 1]; ++q) {
            const double xr = x_bar[p.m_l_row[q]];
            acc -= xr * l[q];
            l_bar[q] -= xr * ukj;
        }
        x_bar[kk] += acc;
    };
    // x began as column j of P (I - M) P^T: -m(t) at each move's row
    auto count = [&](std::uint32_t e, const std::vector<double>& x_bar) {
        by_entry[e] = -m_weight_double[p.m_a_transition[e]] * x_bar[p.m_a_row[e]];
    };
    auto column = [&](std::size_t j, std::vector<double>& x_bar) {
        seed(j, x_bar);
        for (auto e = p.m_u_start[j + 1]; e-- > p.m_u_start[j];) undo(e, x_bar);
        for (auto e = p.m_a_start[j]; e < p.m_a_start[j + 1]; ++e) count(e, x_bar);
        for (auto e = p.m_u_start[j]; e < p.m_u_start[j + 1]; ++e) x_bar[p.m_u_row[e]] = 0;
        for (auto q = p.m_l_start[j]; q < p.m_l_start[j + 1]; ++q) x_bar[p.m_l_row[q]] = 0;
        x_bar[j] = 0;
    };
    std::vector<double> x_bar(n, 0.0);
    if (team && team->size() < 2) team = nullptr;
    const std::size_t groups = team ? static_cast<std::size_t>(team->size())
                                    : static_cast<std::size_t>(std::max(threads, 1));
    if (groups < 2 || n < 2) {
        for (std::size_t j = n; j-- > 0;) column(j, x_bar);
    } else {
        const auto& split = p.split(groups);
        const auto top = static_cast<std::uint32_t>(groups);  // split.group_of's mark of the top
        // each top column's x_bar over its pattern (the rows of U(:, j), j, the rows of L(:, j)),
        // made at the top's rows, for the groups
        std::vector<std::size_t> kept_start(split.top.size() + 1, 0);
        for (std::size_t i = 0; i < split.top.size(); ++i) {
            const auto j = split.top[i];
            kept_start[i + 1] = kept_start[i] + (p.m_u_start[j + 1] - p.m_u_start[j]) + 1 +
                                (p.m_l_start[j + 1] - p.m_l_start[j]);
        }
        std::vector<double> kept(kept_start.back());
        // f(r) for each row r of column j's pattern, in the order `kept` holds them
        auto over_pattern = [&](std::uint32_t j, auto f) {
            for (auto e = p.m_u_start[j]; e < p.m_u_start[j + 1]; ++e) f(p.m_u_row[e]);
            f(j);
            for (auto q = p.m_l_start[j]; q < p.m_l_start[j + 1]; ++q) f(p.m_l_row[q]);
        };
        for (std::size_t i = split.top.size(); i-- > 0;) {
            const auto j = split.top[i];
            seed(j, x_bar);
            for (auto e = p.m_u_start[j + 1]; e-- > p.m_u_start[j];)
                if (split.group_of[p.m_u_row[e]] == top) undo(e, x_bar);
            for (auto e = p.m_a_start[j]; e < p.m_a_start[j + 1]; ++e)
                if (split.group_of[p.m_a_row[e]] == top) count(e, x_bar);
            auto* at = kept.data() + kept_start[i];
            over_pattern(j, [&](std::uint32_t r) { *at++ = std::exchange(x_bar[r], 0.0); });
        }
        auto group = [&](std::size_t g, std::vector<double>& y) {
            const auto mine = static_cast<std::uint32_t>(g);
            for (std::size_t i = split.top.size(); i-- > 0;) {
                const auto j = split.top[i];
                const auto* at = kept.data() + kept_start[i];
                over_pattern(j, [&](std::uint32_t r) { y[r] = *at++; });
                for (auto e = p.m_u_start[j + 1]; e-- > p.m_u_start[j];)
                    if (split.group_of[p.m_u_row[e]] == mine) undo(e, y);
                for (auto e = p.m_a_start[j]; e < p.m_a_start[j + 1]; ++e)
                    if (split.group_of[p.m_a_row[e]] == mine) count(e, y);
                over_pattern(j, [&](std::uint32_t r) { y[r] = 0; });
            }
            const auto& columns = split.groups[g];
            for (auto j = columns.rbegin(); j != columns.rend(); ++j) column(*j, y);
        };
        if (team) {
            // this process's group, then every group's counts to every process: each run of
            // consecutive columns is one place, and the top columns' entries in its rows one
            // packed place
            const auto me = static_cast<std::size_t>(team->rank());
            group(me, x_bar);
            Packed top_a(split.top_a, by_entry, me);
            std::vector<std::vector<Team::Span>> from(groups);
            top_a.add_to(from);
            for (std::size_t g = 0; g < groups; ++g)
                for_each_run(split.groups[g], [&](std::uint32_t first, std::uint32_t last) {
                    const auto from_entry = p.m_a_start[first], to_entry = p.m_a_start[last];
                    if (to_entry > from_entry)
                        from[g].push_back({by_entry.data() + from_entry,
                                           (to_entry - from_entry) * sizeof(double)});
                });
            team->share(from);
            top_a.unpack(by_entry);
        } else {
            const int on = static_cast<int>(groups);  // one thread per group
#pragma omp parallel num_threads(on)
            {
                std::vector<double> y(n, 0.0);
#pragma omp for schedule(static, 1)
                for (std::size_t g = 0; g < groups; ++g) group(g, y);
            }
        }
    }
    out.assign(m_weight_double.size(), 0.0);
    for (std::size_t e = 0; e < by_entry.size(); ++e) out[p.m_a_transition[e]] = by_entry[e];
}

template <typename S>
Factors<S> PathSums::factors() const {
    const auto& p = *m_pattern;
    const Values<S>* v = nullptr;
    if constexpr (std::is_same_v<S, double>)
        v = &m_double;
    else if constexpr (std::is_same_v<S, long double>)
        v = &long_values();
    else
        v = &extended().values;
    return {p.m_position, p.m_l_start, p.m_l_row, p.m_u_start,
            p.m_u_row,    v->l,        v->u,      v->inverse_diag};
}

// Made on first need, once, whichever thread asks first: most evaluations (short trips) never
// solve in Extended, and the copy is 16 bytes per factor entry.
const PathSums::ExtendedCopy& PathSums::extended() const {
    std::call_once(m_extended_once, [this] {
        assign(m_extended.values, long_values());
        m_extended.weights.assign(m_weight.begin(), m_weight.end());
    });
    return m_extended;
}

template Factors<double> PathSums::factors() const;
template Factors<long double> PathSums::factors() const;
template Factors<Extended> PathSums::factors() const;

bool has_avx2() {
#if defined(__x86_64__)
    static const bool yes = __builtin_cpu_supports("avx2");
    return yes;
#else
    return false;
#endif
}

template <typename S>
void PathSums::solve(BasicBlock<S>& x) const {
    has_avx2() ? avx2::solve(factors<S>(), x) : baseline::solve(factors<S>(), x);
}

template <typename S>
void PathSums::solve_transposed(BasicBlock<S>& x) const {
    has_avx2() ? avx2::solve_transposed(factors<S>(), x)
               : baseline::solve_transposed(factors<S>(), x);
}

template <typename S>
std::pair<S, S> PathSums::from_and_to(graph::EdgeIndex from, graph::EdgeIndex to, S s) const {
    return has_avx2() ? avx2::from_and_to(factors<S>(), from.value(), to.value(), s)
                      : baseline::from_and_to(factors<S>(), from.value(), to.value(), s);
}

template <typename S>
void PathSums::move_flows(const BasicBlock<S>& y, const BasicBlock<S>& z,
                          std::vector<double>& out) const {
    const auto& graph = m_pattern->graph();
    const std::vector<S>* w = nullptr;
    if constexpr (std::is_same_v<S, double>)
        w = &m_weight_double;
    else
        w = &extended().weights;
    out.resize(w->size());
    const auto* sources = graph.transition_sources().data();
    const auto* targets = graph.transition_targets().data();
    has_avx2() ? avx2::move_flows(y, z, sources, targets, *w, out.data())
               : baseline::move_flows(y, z, sources, targets, *w, out.data());
}

template void PathSums::move_flows(const BasicBlock<double>&, const BasicBlock<double>&,
                                   std::vector<double>&) const;
template void PathSums::move_flows(const BasicBlock<Extended>&, const BasicBlock<Extended>&,
                                   std::vector<double>&) const;
template void PathSums::solve(BasicBlock<double>&) const;
template void PathSums::solve(BasicBlock<long double>&) const;
template void PathSums::solve(BasicBlock<Extended>&) const;
template void PathSums::solve_transposed(BasicBlock<double>&) const;
template void PathSums::solve_transposed(BasicBlock<long double>&) const;
template void PathSums::solve_transposed(BasicBlock<Extended>&) const;
template std::pair<double, double> PathSums::from_and_to(graph::EdgeIndex, graph::EdgeIndex,
                                                         double) const;
template std::pair<long double, long double> PathSums::from_and_to(graph::EdgeIndex,
                                                                   graph::EdgeIndex,
                                                                   long double) const;

}  // namespace routepref::maxent
