#pragma once
// The drawing layer of the figures: an SVG document built with pugixml (so every name and
// label is escaped), discrete colour classes, a map frame that projects a road graph's local
// metres into the drawing, and chart axes with round ticks. Coordinates are written with one
// decimal: a figure's bytes depend only on its content, so the committed figures of the demo
// change only when the model does.
#include <optional>
#include <pugixml.hpp>
#include <string>
#include <vector>

#include "graph/road_graph.hpp"

namespace routepref::plot {

struct Rgb {
    int r = 0, g = 0, b = 0;
    std::string hex() const;  // "#rrggbb"
};

// Colour classes of the legends: a map colours each edge by one of them, never in between.
// Diverging (blue: cheaper than its travel time says, grey: as expected, red: dearer), 9 classes.
const std::vector<Rgb>& diverging_classes();
// Sequential heat (pale yellow to dark red), 6 classes.
const std::vector<Rgb>& heat_classes();
// Distinct line colours of the charts and routes.
Rgb series_colour(std::size_t i);

class Svg {
  public:
    Svg(double width, double height, const std::string& title);
    double width() const { return m_width; }
    double height() const { return m_height; }

    // The group elements go into (the document root by default).
    pugi::xml_node root() { return m_svg; }
    pugi::xml_node group(pugi::xml_node parent, const std::string& id);
    pugi::xml_node path(pugi::xml_node parent, const std::string& d, const std::string& stroke,
                        double stroke_width, const std::string& fill = "none");
    pugi::xml_node line(pugi::xml_node parent, double x1, double y1, double x2, double y2,
                        const std::string& stroke, double stroke_width);
    pugi::xml_node rect(pugi::xml_node parent, double x, double y, double w, double h,
                        const std::string& fill, const std::string& stroke = "none");
    pugi::xml_node circle(pugi::xml_node parent, double cx, double cy, double r,
                          const std::string& fill, const std::string& stroke = "none");
    pugi::xml_node text(pugi::xml_node parent, double x, double y, const std::string& content,
                        double size = 12, const std::string& anchor = "start");

    std::string str() const;

  private:
    double m_width, m_height;
    pugi::xml_document m_doc;
    pugi::xml_node m_svg;
};

std::string number(double v);  // one decimal, no trailing ".0"

// Projects a graph's local metres (shape_xy) into a box of the drawing, y upwards, one scale
// for both axes; the polyline of an edge as path data; a scale bar of a round length.
struct Extent {
    double min_x, min_y, max_x, max_y;  // local metres
};

class MapFrame {
  public:
    // The whole graph, or `extent` of it, fitted into the box (x, y, w, h).
    MapFrame(const graph::RoadGraph& g, double x, double y, double w, double h,
             std::optional<Extent> extent = std::nullopt);
    // Whether edge e comes into the drawn extent (edges beyond it need not be drawn).
    bool shows(graph::EdgeIndex e) const;
    double px(double mx) const { return m_x0 + (mx - m_min_x) * m_scale; }
    double py(double my) const { return m_y0 - (my - m_min_y) * m_scale; }
    std::string edge_path(graph::EdgeIndex e) const;
    void scale_bar(Svg& svg, pugi::xml_node parent, double x, double y) const;

  private:
    const graph::RoadGraph& m_graph;
    Extent m_extent{};
    double m_min_x = 0, m_min_y = 0, m_scale = 1, m_x0 = 0, m_y0 = 0;
};

// A chart's plotting box with linear or log10 axes and round ticks.
class Axes {
  public:
    Axes(double x, double y, double w, double h, double x_min, double x_max, double y_min,
         double y_max, bool log_y = false);
    double px(double vx) const;
    double py(double vy) const;
    // x_ticks false: a category axis, labelled by the caller
    void draw(Svg& svg, pugi::xml_node parent, const std::string& x_label,
              const std::string& y_label, bool x_ticks = true) const;

  private:
    double m_x, m_y, m_w, m_h, m_x_min, m_x_max, m_y_min, m_y_max;
    bool m_log_y;
};

// Round tick values covering [lo, hi], about `count` of them.
std::vector<double> ticks(double lo, double hi, int count = 5);

}  // namespace routepref::plot
