#pragma once
// The figures of `routepref plot` and of validate/demo --figures, as SVG text: maps of a road
// graph (learned costs, routes, a destination posterior), each with a title, a legend and a
// scale bar, and charts (training per iteration, weights with intervals, evaluation bars).
// The inputs are plain values; what to draw is the caller's (pipeline/figures.cpp).
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "graph/road_graph.hpp"
#include "plot/svg.hpp"

namespace routepref::plot {

// Every edge coloured by its learned cost relative to its travel time (cost / travel time,
// over the median of that ratio: 1 = as the travel time says), in the 9 diverging classes of
// half a power of two each; the `hot_spots` costliest turns marked with circles.
// The class colour of every edge for cost_map (and the server's map page).
std::vector<Rgb> cost_colours(const graph::RoadGraph& g, const Eigen::VectorXd& edge_cost);
std::string cost_map(const graph::RoadGraph& g, const Eigen::VectorXd& edge_cost,
                     const Eigen::VectorXd& transition_cost, const std::string& title,
                     std::size_t hot_spots = 20);

struct DrawnRoute {
    std::vector<graph::EdgeIndex> edges;
    std::string label;  // in the legend, e.g. "model: p = 0.31, 2.4 km"
    Rgb colour;
    double width = 3;
    bool dashed = false;
};
// The network in grey under the routes, the first route's start and end marked.
std::string route_map(const graph::RoadGraph& g, const std::vector<DrawnRoute>& routes,
                      const std::string& title);

// The trip so far in black over the posterior P(destination edge) as a heat layer: edges
// coloured by their probability relative to the most probable one, in 6 classes (below a
// thousandth of it, not coloured).
std::string destination_map(const graph::RoadGraph& g,
                            const std::vector<graph::EdgeIndex>& observed,
                            const std::vector<double>& posterior, const std::string& title);

struct TrainingRun {
    double l2 = 0;
    std::vector<double> loss, gradient_norm, validation_nll;  // per iteration (NaN: none)
};
// Loss, gradient norm (log scale) and validation NLL per iteration, one line per λ.
std::string training_chart(const std::vector<TrainingRun>& runs, const std::string& title);

struct Weight {
    std::string name;
    double value = 0;
    double lower = 0, upper = 0;  // interval (NaN where there is none)
    std::optional<double> truth;
};
// A bar per weight with its interval as a whisker and the true value as a mark.
std::string weights_chart(const std::vector<Weight>& weights, const std::string& title,
                          const std::string& interval_label);

struct MetricGroup {
    std::string method;
    std::vector<double> values;  // one per metric, in [0, 1]; NaN: not defined
};
// Grouped bars: for each metric a bar per method.
std::string metric_bars(const std::vector<std::string>& metrics,
                        const std::vector<MetricGroup>& methods, const std::string& title);

}  // namespace routepref::plot
