#pragma once
// The house's one edge-based shortest-path engine: Dijkstra, or A* with a heuristic, over the
// edges of a RoadGraph, where moving along transition t onto edge a costs `cost(t, a)`.
// Route queries (graph/shortest_path.hpp), the map matcher's bounded searches between
// candidates (matching/) and the landmark distances of A* (graph/landmarks.hpp) are all this
// loop with their own cost, start, stop and direction.
//
// Labels live in dense arrays that are kept between runs and reset through the edges a run
// touched, so many short searches on a large graph cost what they explore, not the graph's
// size. Ties are broken by the heap of (key, edge) pairs: the same inputs give the same tree.
#include <algorithm>
#include <cassert>
#include <cstdint>
#include <functional>
#include <limits>
#include <span>
#include <utility>
#include <vector>

#include "graph/road_graph.hpp"

namespace routepref::graph {

class EdgeSearch {
  public:
    static constexpr double kInf = std::numeric_limits<double>::infinity();

    // What to do with an edge just settled (popped at its final distance).
    enum class Next {
        expand,           // relax its transitions and go on
        stop,             // stop now, without relaxing it
        expand_and_stop,  // relax its transitions, then stop
    };

    // A backward search follows transitions against their direction: distance(e) is then the
    // cost of the best path from e to the start, each move still priced cost(t, target of t).
    enum class Direction { forward, backward };

    explicit EdgeSearch(const RoadGraph& graph, Direction direction = Direction::forward)
        : m_graph(graph),
          m_backward(direction == Direction::backward),
          m_dist(graph.num_edges(), kInf),
          m_parent(graph.num_edges(), EdgeIndex::kInvalid) {}

    // A search from edge `from` itself: it is settled at distance 0.
    void start_at(EdgeIndex from) {
        reset();
        label(from.value(), 0, EdgeIndex::kInvalid, 0);
    }
    // A search from the end of edge `from`: its successors are the sources, each at the cost
    // of moving onto it; `from` is reached again only through a cycle. Forward searches only.
    template <class Cost>
    void start_after(EdgeIndex from, const Cost& cost) {
        reset();
        assert(!m_backward);
        const auto first_out = m_graph.first_out();
        const auto targets = m_graph.transition_targets();
        for (auto t = first_out[from.value()]; t < first_out[from.value() + 1]; ++t)
            label(targets[t], cost(t, targets[t]), from.value(), 0);
    }

    // Runs the search begun by start_at / start_after. cost(t, a) >= 0 for transition t onto
    // edge a; heuristic(a) a lower bound on the rest (0 for Dijkstra); settle(e, d) -> Next.
    template <class Cost, class Heuristic, class Settle>
    void run(const Cost& cost, const Heuristic& heuristic, const Settle& settle) {
        const auto first_out = m_graph.first_out();
        const auto targets = m_graph.transition_targets();
        const auto first_in = m_graph.first_in();
        const auto in_transitions = m_graph.in_transitions();
        const auto sources = m_graph.transition_sources();
        while (!m_heap.empty()) {
            std::pop_heap(m_heap.begin(), m_heap.end(), std::greater<>());
            const auto [key, e] = m_heap.back();
            m_heap.pop_back();
            if (key > m_dist[e] + heuristic(e)) continue;  // stale entry
            const Next next = settle(EdgeIndex(e), m_dist[e]);
            if (next == Next::stop) return;
            const double d = m_dist[e];
            if (m_backward) {
                for (auto i = first_in[e]; i < first_in[e + 1]; ++i) {
                    const auto t = in_transitions[i], k = sources[t];
                    const double dk = d + cost(t, e);
                    if (dk < m_dist[k]) label(k, dk, e, heuristic(k));
                }
            } else {
                for (auto t = first_out[e]; t < first_out[e + 1]; ++t) {
                    const auto a = targets[t];
                    const double da = d + cost(t, a);
                    if (da < m_dist[a]) label(a, da, e, heuristic(a));
                }
            }
            if (next == Next::expand_and_stop) return;
        }
    }

    // Distance of the last run's label of e (tentative if e was not settled; kInf if never
    // reached), and the edge it was reached from (invalid for the start; the next edge towards
    // the start in a backward search).
    double distance(EdgeIndex e) const { return m_dist[e.value()]; }
    EdgeIndex parent(EdgeIndex e) const { return EdgeIndex(m_parent[e.value()]); }

  private:
    void reset() {
        for (auto e : m_touched) m_dist[e] = kInf, m_parent[e] = EdgeIndex::kInvalid;
        m_touched.clear();
        m_heap.clear();
    }
    void label(std::uint32_t a, double d, std::uint32_t from, double h) {
        if (d >= m_dist[a]) return;
        if (m_dist[a] == kInf) m_touched.push_back(a);
        m_dist[a] = d, m_parent[a] = from;
        m_heap.emplace_back(d + h, a);
        std::push_heap(m_heap.begin(), m_heap.end(), std::greater<>());
    }

    const RoadGraph& m_graph;
    bool m_backward;
    std::vector<double> m_dist;
    std::vector<std::uint32_t> m_parent;
    std::vector<std::uint32_t> m_touched;
    std::vector<std::pair<double, std::uint32_t>> m_heap;  // (key, edge), a min-heap
};

// Distances from the end of edge `from`, settled in order up to `bound`, until every edge of
// `goals` is settled (the edge settled last is still expanded). Labels beyond the bound or
// not yet settled stay as tentative distances. The map matcher's search between candidates.
template <class Cost>
void search_to_goals(EdgeSearch& search, EdgeIndex from, const Cost& cost, double bound,
                     std::span<const EdgeIndex> goals) {
    search.start_after(from, cost);
    std::size_t open = goals.size();
    if (open == 0) return;
    search.run(
        cost, [](std::uint32_t) { return 0.0; },
        [&](EdgeIndex e, double d) {
            if (d > bound) return EdgeSearch::Next::stop;
            open -= static_cast<std::size_t>(std::count(goals.begin(), goals.end(), e));
            return open > 0 ? EdgeSearch::Next::expand : EdgeSearch::Next::expand_and_stop;
        });
}

}  // namespace routepref::graph
