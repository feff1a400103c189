#include "plot/figures.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>

namespace routepref::plot {

using graph::EdgeIndex;

namespace {

constexpr double kMapW = 900, kMapH = 700;
// the map's box: left of the legend column
constexpr double kBoxX = 20, kBoxY = 40, kBoxW = 640, kBoxH = 620, kLegendX = 690;

std::string fixed(double v, int digits) {
    std::ostringstream s;
    s.setf(std::ios::fixed);
    s.precision(digits);
    s << v;
    return s.str();
}

void legend_title(Svg& svg, pugi::xml_node g, double y, const std::string& text) {
    svg.text(g, kLegendX, y, text, 12).append_attribute("font-weight") = "bold";
}

void swatch(Svg& svg, pugi::xml_node g, double y, const Rgb& c, const std::string& label) {
    svg.rect(g, kLegendX, y - 10, 22, 12, c.hex(), "#999999");
    svg.text(g, kLegendX + 30, y, label, 11);
}

void legend_line(Svg& svg, pugi::xml_node g, double y, const Rgb& c, double width, bool dashed,
                 const std::string& label) {
    auto l = svg.line(g, kLegendX, y - 4, kLegendX + 26, y - 4, c.hex(), width);
    if (dashed) l.append_attribute("stroke-dasharray") = "6 4";
    svg.text(g, kLegendX + 34, y, label, 11);
}

// The edges the frame shows, in grey, clipped to the map's box.
void grey_network(Svg& svg, pugi::xml_node parent, const MapFrame& frame,
                  const graph::RoadGraph& g) {
    auto clip = parent.append_child("clipPath");
    clip.append_attribute("id") = "map-box";
    svg.rect(clip, kBoxX, kBoxY, kBoxW, kBoxH, "#ffffff");
    auto net = svg.group(parent, "network");
    net.append_attribute("clip-path") = "url(#map-box)";
    for (std::uint32_t e = 0; e < g.num_edges(); ++e)
        if (frame.shows(EdgeIndex(e))) svg.path(net, frame.edge_path(EdgeIndex(e)), "#d0d0d0", 0.8);
}

// The routes' extent with a margin of a quarter of its size and at least 300 m.
Extent around(const graph::RoadGraph& g, const std::vector<DrawnRoute>& routes) {
    constexpr double inf = std::numeric_limits<double>::infinity();
    Extent x{inf, inf, -inf, -inf};
    for (const auto& r : routes)
        for (auto e : r.edges)
            for (auto p : g.shape_xy(e)) {
                x.min_x = std::min(x.min_x, p.x), x.max_x = std::max(x.max_x, p.x);
                x.min_y = std::min(x.min_y, p.y), x.max_y = std::max(x.max_y, p.y);
            }
    const double margin = std::max({300.0, (x.max_x - x.min_x) / 4, (x.max_y - x.min_y) / 4});
    return {x.min_x - margin, x.min_y - margin, x.max_x + margin, x.max_y + margin};
}

}  // namespace

std::vector<Rgb> cost_colours(const graph::RoadGraph& g, const Eigen::VectorXd& edge_cost) {
    const std::size_t n = g.num_edges();
    std::vector<double> ratio(n, std::numeric_limits<double>::quiet_NaN()), finite;
    for (std::size_t e = 0; e < n; ++e) {
        const double t = g.travel_time_s(EdgeIndex(e));
        if (t > 0 && std::isfinite(t)) finite.push_back(ratio[e] = edge_cost[e] / t);
    }
    double median = 1;
    if (!finite.empty()) {
        std::nth_element(finite.begin(), finite.begin() + finite.size() / 2, finite.end());
        median = finite[finite.size() / 2];
    }
    const auto& classes = diverging_classes();
    std::vector<Rgb> out(n, classes[4]);  // no travel time: drawn as "as expected"
    for (std::size_t e = 0; e < n; ++e)
        if (std::isfinite(ratio[e]) && median > 0) {
            const double l = ratio[e] > 0 ? std::log2(ratio[e] / median) : -1e9;
            out[e] = classes[std::clamp(static_cast<int>(std::lround(2 * l)) + 4, 0, 8)];
        }
    return out;
}

std::string cost_map(const graph::RoadGraph& g, const Eigen::VectorXd& edge_cost,
                     const Eigen::VectorXd& transition_cost, const std::string& title,
                     std::size_t hot_spots) {
    Svg svg(kMapW, kMapH, title);
    const MapFrame frame(g, kBoxX, kBoxY, kBoxW, kBoxH);
    const auto& classes = diverging_classes();
    const auto colours = cost_colours(g, edge_cost);
    auto edges = svg.group(svg.root(), "edges");
    for (std::size_t e = 0; e < g.num_edges(); ++e)
        svg.path(edges, frame.edge_path(EdgeIndex(e)), colours[e].hex(), 1.4);
    // the costliest turns: circles at their junctions, larger for dearer
    std::vector<std::uint32_t> order(g.num_transitions());
    std::iota(order.begin(), order.end(), 0u);
    std::stable_sort(order.begin(), order.end(),
                     [&](auto a, auto b) { return transition_cost[a] > transition_cost[b]; });
    const double top = order.empty() ? 0 : transition_cost[order.front()];
    auto spots = svg.group(svg.root(), "turn-hot-spots");
    for (std::size_t i = 0; i < order.size() && i < hot_spots && top > 0; ++i) {
        const auto t = order[i];
        if (!(transition_cost[t] > 0)) break;
        const auto p = g.shape_xy(g.transition_source(graph::TransitionIndex(t))).back();
        svg.circle(spots, frame.px(p.x), frame.py(p.y), 3 + 6 * transition_cost[t] / top, "none",
                   "#ff7f0e")
            .append_attribute("stroke-width") = "2";
    }
    auto legend = svg.group(svg.root(), "legend");
    legend_title(svg, legend, 60, "learned cost / travel time");
    legend_title(svg, legend, 76, "(relative to the median)");
    const char* labels[] = {"x 1/4 or less", "x 0.35", "x 1/2",  "x 0.71",     "x 1",
                            "x 1.41",        "x 2",    "x 2.83", "x 4 or more"};
    for (int c = 8; c >= 0; --c) swatch(svg, legend, 100 + (8 - c) * 20, classes[c], labels[c]);
    svg.text(legend, kLegendX, 300, "red: avoided, blue: preferred", 11);
    if (top > 0) {
        svg.circle(legend, kLegendX + 11, 326, 6, "none", "#ff7f0e")
            .append_attribute("stroke-width") = "2";
        svg.text(legend, kLegendX + 30, 330,
                 "costliest turns (top " + std::to_string(std::min(hot_spots, order.size())) + ")",
                 11);
    }
    frame.scale_bar(svg, svg.root(), kBoxX + 10, kMapH - 20);
    return svg.str();
}

std::string route_map(const graph::RoadGraph& g, const std::vector<DrawnRoute>& routes,
                      const std::string& title) {
    Svg svg(kMapW, kMapH, title);
    bool any = false;
    for (const auto& r : routes) any = any || !r.edges.empty();
    const MapFrame frame(g, kBoxX, kBoxY, kBoxW, kBoxH,
                         any ? std::optional<Extent>(around(g, routes)) : std::nullopt);
    grey_network(svg, svg.root(), frame, g);
    auto drawn = svg.group(svg.root(), "routes");
    auto legend = svg.group(svg.root(), "legend");
    legend_title(svg, legend, 60, "routes");
    for (std::size_t i = 0; i < routes.size(); ++i) {
        const auto& r = routes[i];
        std::string d;
        for (auto e : r.edges) {
            if (!d.empty()) d += ' ';
            d += frame.edge_path(e);
        }
        auto p = svg.path(drawn, d, r.colour.hex(), r.width);
        p.append_attribute("class") = "route";
        p.append_attribute("stroke-opacity") = "0.85";
        if (r.dashed) p.append_attribute("stroke-dasharray") = "8 5";
        legend_line(svg, legend, 84 + 22.0 * static_cast<double>(i), r.colour, r.width, r.dashed,
                    r.label);
    }
    if (!routes.empty() && !routes.front().edges.empty()) {
        const auto a = g.shape_xy(routes.front().edges.front()).front();
        const auto b = g.shape_xy(routes.front().edges.back()).back();
        svg.circle(drawn, frame.px(a.x), frame.py(a.y), 6, "#2ca02c", "#ffffff");
        svg.circle(drawn, frame.px(b.x), frame.py(b.y), 6, "#d62728", "#ffffff");
        const double y = 84 + 22.0 * static_cast<double>(routes.size()) + 10;
        svg.circle(legend, kLegendX + 11, y - 4, 6, "#2ca02c");
        svg.text(legend, kLegendX + 34, y, "start", 11);
        svg.circle(legend, kLegendX + 11, y + 18, 6, "#d62728");
        svg.text(legend, kLegendX + 34, y + 22, "end", 11);
    }
    frame.scale_bar(svg, svg.root(), kBoxX + 10, kMapH - 20);
    return svg.str();
}

std::string destination_map(const graph::RoadGraph& g, const std::vector<EdgeIndex>& observed,
                            const std::vector<double>& posterior, const std::string& title) {
    Svg svg(kMapW, kMapH, title);
    const MapFrame frame(g, kBoxX, kBoxY, kBoxW, kBoxH);
    grey_network(svg, svg.root(), frame, g);
    const double top =
        posterior.empty() ? 0 : *std::max_element(posterior.begin(), posterior.end());
    const double bounds[] = {1e-3, 1e-2, 0.05, 0.1, 0.2, 0.5};  // relative to the top
    const auto& classes = heat_classes();
    auto heat = svg.group(svg.root(), "posterior");
    // dimmest first, so that the likeliest edges are drawn on top
    for (int c = 0; c < 6 && top > 0; ++c)
        for (std::size_t e = 0; e < posterior.size(); ++e) {
            const double rel = posterior[e] / top;
            const int k =
                static_cast<int>(std::upper_bound(std::begin(bounds), std::end(bounds), rel) -
                                 std::begin(bounds)) -
                1;
            if (k == c) svg.path(heat, frame.edge_path(EdgeIndex(e)), classes[c].hex(), 3);
        }
    auto trip = svg.group(svg.root(), "observed");
    std::string d;
    for (auto e : observed) {
        if (!d.empty()) d += ' ';
        d += frame.edge_path(e);
    }
    if (!d.empty()) svg.path(trip, d, "#000000", 4);
    if (!observed.empty()) {
        const auto p = g.shape_xy(observed.back()).back();
        svg.circle(trip, frame.px(p.x), frame.py(p.y), 6, "#000000", "#ffffff");
    }
    auto legend = svg.group(svg.root(), "legend");
    legend_title(svg, legend, 60, "P(destination edge)");
    legend_title(svg, legend, 76, "relative to the likeliest");
    const char* labels[] = {"0.1 % - 1 %", "1 % - 5 %",   "5 % - 10 %",
                            "10 % - 20 %", "20 % - 50 %", "50 % - 100 %"};
    for (int c = 5; c >= 0; --c) swatch(svg, legend, 100 + (5 - c) * 20, classes[c], labels[c]);
    legend_line(svg, legend, 240, {0, 0, 0}, 4, false, "the trip so far");
    frame.scale_bar(svg, svg.root(), kBoxX + 10, kMapH - 20);
    return svg.str();
}

std::string training_chart(const std::vector<TrainingRun>& runs, const std::string& title) {
    const double w = 800, h = 760;
    Svg svg(w, h, title);
    struct Panel {
        const char* label;
        std::vector<double> TrainingRun::*values;
        bool log;
    };
    const Panel panels[] = {{"loss per trip", &TrainingRun::loss, false},
                            {"gradient norm", &TrainingRun::gradient_norm, true},
                            {"validation NLL per trip", &TrainingRun::validation_nll, false}};
    std::size_t iterations = 1;
    for (const auto& r : runs) iterations = std::max(iterations, r.loss.size());
    for (std::size_t p = 0; p < 3; ++p) {
        const auto& panel = panels[p];
        double lo = std::numeric_limits<double>::infinity(), hi = -lo;
        for (const auto& r : runs)
            for (double v : r.*panel.values)
                if (std::isfinite(v) && (!panel.log || v > 0))
                    lo = std::min(lo, v), hi = std::max(hi, v);
        if (!std::isfinite(lo)) lo = 0, hi = 1;
        if (!(hi > lo)) hi = lo + (panel.log ? lo : 1), lo -= panel.log ? lo / 2 : 0;
        const double margin = panel.log ? 0 : (hi - lo) * 0.05;
        const Axes axes(80, 50 + 230.0 * static_cast<double>(p), 560, 170, 1,
                        static_cast<double>(iterations), lo - margin, hi + margin, panel.log);
        auto g = svg.group(svg.root(), std::string("panel-") + std::to_string(p + 1));
        axes.draw(svg, g, p == 2 ? "iteration" : "", panel.label);
        for (std::size_t i = 0; i < runs.size(); ++i) {
            std::string d;
            const auto& values = runs[i].*panel.values;
            for (std::size_t k = 0; k < values.size(); ++k) {
                if (!std::isfinite(values[k]) || (panel.log && !(values[k] > 0))) continue;
                d += (d.empty() ? "M" : " L") + number(axes.px(static_cast<double>(k + 1))) + " " +
                     number(axes.py(values[k]));
            }
            if (!d.empty()) svg.path(g, d, series_colour(i + 1).hex(), 2);
        }
    }
    auto legend = svg.group(svg.root(), "legend");
    svg.text(legend, 660, 60, "L2 weight", 12).append_attribute("font-weight") = "bold";
    for (std::size_t i = 0; i < runs.size(); ++i) {
        std::ostringstream s;
        s << "lambda = " << runs[i].l2;
        svg.line(legend, 660, 80 + 20.0 * static_cast<double>(i), 686,
                 80 + 20.0 * static_cast<double>(i), series_colour(i + 1).hex(), 2);
        svg.text(legend, 692, 84 + 20.0 * static_cast<double>(i), s.str(), 11);
    }
    return svg.str();
}

std::string weights_chart(const std::vector<Weight>& weights, const std::string& title,
                          const std::string& interval_label) {
    const double w = 920, h = 500;
    Svg svg(w, h, title);
    double hi = 0;
    for (const auto& x : weights) {
        hi = std::max(hi, x.value);
        if (std::isfinite(x.upper)) hi = std::max(hi, x.upper);
        if (x.truth) hi = std::max(hi, *x.truth);
    }
    if (!(hi > 0)) hi = 1;
    const double n = std::max<double>(1, static_cast<double>(weights.size()));
    const Axes axes(80, 50, 540, 330, 0, n, 0, hi * 1.1);
    auto g = svg.group(svg.root(), "weights");
    axes.draw(svg, g, "", "weight", false);
    const double slot = 540 / n;
    bool any_interval = false, any_truth = false;
    for (std::size_t i = 0; i < weights.size(); ++i) {
        const auto& x = weights[i];
        const double cx = 80 + slot * (static_cast<double>(i) + 0.5), bw = slot * 0.5;
        svg.rect(g, cx - bw / 2, axes.py(x.value), bw, axes.py(0) - axes.py(x.value), "#4393c3")
            .append_attribute("class") = "bar";
        if (std::isfinite(x.lower) && std::isfinite(x.upper)) {
            any_interval = true;
            const double lo = std::max(0.0, x.lower);
            svg.line(g, cx, axes.py(lo), cx, axes.py(x.upper), "#000000", 1.5);
            svg.line(g, cx - 6, axes.py(lo), cx + 6, axes.py(lo), "#000000", 1.5);
            svg.line(g, cx - 6, axes.py(x.upper), cx + 6, axes.py(x.upper), "#000000", 1.5);
        }
        if (x.truth) {
            any_truth = true;
            svg.line(g, cx - bw / 2 - 4, axes.py(*x.truth), cx + bw / 2 + 4, axes.py(*x.truth),
                     "#d62728", 3)
                .append_attribute("class") = "truth";
        }
        auto t = svg.text(g, cx, 396, x.name, 10, "end");
        t.append_attribute("transform") = ("rotate(-35 " + number(cx) + " 396)").c_str();
    }
    auto legend = svg.group(svg.root(), "legend");
    svg.rect(legend, 640, 60, 22, 12, "#4393c3");
    svg.text(legend, 670, 70, "learned", 11);
    double y = 92;
    if (any_interval) {
        svg.line(legend, 651, y - 10, 651, y + 2, "#000000", 1.5);
        svg.text(legend, 670, y, interval_label, 11);
        y += 22;
    }
    if (any_truth) {
        svg.line(legend, 640, y - 4, 662, y - 4, "#d62728", 3);
        svg.text(legend, 670, y, "true (the drivers' profile)", 11);
    }
    return svg.str();
}

std::string metric_bars(const std::vector<std::string>& metrics,
                        const std::vector<MetricGroup>& methods, const std::string& title) {
    const double w = 800, h = 460;
    Svg svg(w, h, title);
    const Axes axes(80, 50, 540, 320, 0,
                    static_cast<double>(std::max<std::size_t>(metrics.size(), 1)), 0, 1);
    auto g = svg.group(svg.root(), "bars");
    axes.draw(svg, g, "", "share", false);
    const double slot = 540 / static_cast<double>(std::max<std::size_t>(metrics.size(), 1));
    const double bw = slot * 0.8 / static_cast<double>(std::max<std::size_t>(methods.size(), 1));
    for (std::size_t m = 0; m < metrics.size(); ++m) {
        const double x0 = 80 + slot * static_cast<double>(m) + slot * 0.1;
        for (std::size_t k = 0; k < methods.size(); ++k) {
            const double v = m < methods[k].values.size() ? methods[k].values[m] : NAN;
            if (!std::isfinite(v)) continue;
            const double x = x0 + bw * static_cast<double>(k);
            svg.rect(g, x, axes.py(v), bw * 0.9, axes.py(0) - axes.py(v),
                     series_colour(k + 1).hex())
                .append_attribute("class") = "bar";
            svg.text(g, x + bw * 0.45, axes.py(v) - 3, fixed(v, 2), 9, "middle");
        }
        svg.text(g, x0 + slot * 0.4, 392, metrics[m], 11, "middle");
    }
    auto legend = svg.group(svg.root(), "legend");
    for (std::size_t k = 0; k < methods.size(); ++k) {
        const double y = 70 + 20.0 * static_cast<double>(k);
        svg.rect(legend, 640, y - 10, 22, 12, series_colour(k + 1).hex());
        svg.text(legend, 670, y, methods[k].method, 11);
    }
    return svg.str();
}

}  // namespace routepref::plot
