#pragma once
// HMM map matching (Newson & Krumm 2009) of GPS points onto the edge-based road graph.
//
// Candidates (matching/candidates.hpp): the edges within `radius_m` of a point, at most
// `max_candidates` nearest, each with its offset along the edge.
// Emission: Gaussian in the point-to-edge distance (sigma_m). Transition: exponential in
// |straight distance between the two candidates' positions - route distance| (beta_m), where
// the route distance (edge lengths plus the straight distance across each junction) comes from
// a bounded edge-based Dijkstra (graph/edge_search.hpp) that only follows allowed transitions
// (each U-turn costs `uturn_penalty_m`). Newson & Krumm compare with the distance between the
// points themselves. Viterbi and forward-backward over a flat lattice (matching/hmm.hpp), in
// log space.
//
// Sparse fixes (15-60 s apart, as taxi fleets log them) need three things 1 Hz fixes do not:
//  - the search bound grows with the time between the fixes (MatchOptions::max_route_speed_mps),
//    so a block's detour between fixes 15 s apart is found, and a break means that no route
//    fits at a plausible speed;
//  - a fix no route reaches, while the next fixes connect to the one before it, is dropped as
//    an outlier instead of breaking the trace (at most max_outliers in a row);
//  - a fix inside the map near no road is skipped, and the span goes on past it; a fix beyond
//    the network's area clips the trip (MatchResult::outside).
// With times, points that would need an impossible speed (a GPS jump out and back) are dropped
// first and reported as outliers. Where no route fits, the trace is split there and the break
// is reported; nothing is bridged silently.
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "graph/geometry.hpp"
#include "graph/road_graph.hpp"
#include "matching/candidates.hpp"

namespace routepref::matching {

struct MatchOptions {
    double sigma_m = 10;   // GPS noise (Newson & Krumm use 4.07 m)
    double beta_m = 5;     // tolerance for route vs straight-line distance
    double radius_m = 50;  // candidate search radius
    int max_candidates = 8;
    // The search for a route between two fixes first goes as far as route_factor times their
    // straight distance plus route_slack_m. Where no candidate is reached so, and the fixes carry
    // times, it goes on as far as max_route_speed_mps allows in the time between them (plus
    // twice the radius): a break only where no route fits at a plausible speed.
    double route_factor = 2.0;
    double route_slack_m = 200;
    double max_route_speed_mps = 40;
    // Added to a route's distance per U-turn in it: otherwise a point that noise (or a junction's
    // internal lane) puts nearer the opposite edge buys a U-turn out and back on a short edge.
    double uturn_penalty_m = 50;
    // Closer to the last used point: skipped, the last point always kept. Newson & Krumm skip
    // within 2 sigma: a stopped car's scattered fixes are no route.
    double min_move_m = 20;
    // A matched path back onto one of its edges within this many metres is a stopped car's
    // noise, not a route: the loop is cut out.
    double max_loop_m = 50;
    double max_speed_mps = 60;  // faster jumps from the last kept point are outliers
    int max_outliers = 3;       // a jump that lasts longer is real: the trace moved on
};

// Where one matched point lies on its span's path.
struct PointOnPath {
    std::size_t point = 0;     // the caller's point number
    std::size_t edge_pos = 0;  // index into MatchedSpan::edges
    double offset_m = 0;       // metres from that edge's start
};

struct MatchedSpan {
    std::vector<graph::EdgeIndex> edges;  // the matched path, consecutive edges connected
    std::size_t first_point = 0, last_point = 0;
    std::vector<PointOnPath> points;  // the span's matched points, in order
    // Mean over the span's points of the posterior probability of the chosen candidate
    // (forward-backward over the same HMM): near 1 when the match is unambiguous, 0.5 for a
    // trace that fits two roads equally well.
    double confidence = 0;
};

struct TimedEdge {
    graph::EdgeIndex edge;
    double entry = 0, exit = 0;  // seconds
};
// Entry and exit time per edge of a span, interpolated linearly in distance along the path
// between the matched points around each edge boundary; the first edge is entered at the
// first point's time and the last left at the last point's. `points` as given to match().
std::vector<TimedEdge> edge_times(const graph::RoadGraph& graph, const MatchedSpan& span,
                                  std::span<const graph::GpsPoint> points);

struct MatchResult {
    std::vector<MatchedSpan> spans;  // split where the trace breaks
    // Points inside the network's area with no candidate (skipped, the span goes on past
    // them), and outliers.
    std::vector<std::size_t> unmatched;
    // Points beyond the network's area (CandidateIndex::inside_area): the trip is clipped
    // where it leaves the map and a new span starts where it comes back.
    std::vector<std::size_t> outside;
    std::size_t breaks = 0;    // splits for lack of a route between points
    std::size_t outliers = 0;  // points dropped for an impossible speed
};

class MapMatcher {
  public:
    MapMatcher(const graph::RoadGraph& graph, MatchOptions options = {});
    ~MapMatcher();
    MapMatcher(const MapMatcher&) = delete;
    MapMatcher& operator=(const MapMatcher&) = delete;

    // The points' times enable the outlier check; points without times (all t equal) are
    // all used.
    MatchResult match(std::span<const graph::GpsPoint> points) const;

    const CandidateIndex& index() const { return m_index; }

  private:
    // Outliers dropped and points too close to the last used one skipped: the point numbers
    // the HMM runs on, and the outliers.
    void select_points(std::span<const graph::GpsPoint> points, std::vector<std::size_t>& kept,
                       std::vector<std::size_t>& dropped) const;
    struct Trace;  // one match() call's points, candidates and search
    // The span being matched: its used point numbers, and the search bound each step was
    // found within (from the step before).
    struct OpenSpan {
        std::vector<std::size_t> steps;
        std::vector<double> bounds;
    };
    // The span's path through its chosen candidates, loops of a stopped car cut out.
    MatchedSpan trace_path(Trace& trace, const OpenSpan& open,
                           const std::vector<std::size_t>& chosen) const;

    const graph::RoadGraph& m_graph;
    MatchOptions m_options;
    CandidateIndex m_index;
};

}  // namespace routepref::matching
