#include "plot/svg.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

namespace routepref::plot {

std::string Rgb::hex() const {
    char buf[8];
    std::snprintf(buf, sizeof buf, "#%02x%02x%02x", r, g, b);
    return buf;
}

const std::vector<Rgb>& diverging_classes() {
    // ColorBrewer's RdBu, 9 classes, reversed: blue for "cheaper", red for "dearer"
    static const std::vector<Rgb> c = {{33, 102, 172},  {67, 147, 195},  {146, 197, 222},
                                       {209, 229, 240}, {200, 200, 200}, {253, 219, 199},
                                       {244, 165, 130}, {214, 96, 77},   {178, 24, 43}};
    return c;
}

const std::vector<Rgb>& heat_classes() {
    // ColorBrewer's YlOrRd, 6 classes
    static const std::vector<Rgb> c = {{255, 255, 178}, {254, 217, 118}, {254, 178, 76},
                                       {253, 141, 60},  {240, 59, 32},   {189, 0, 38}};
    return c;
}

Rgb series_colour(std::size_t i) {
    static const Rgb c[] = {{0, 0, 0},     {204, 0, 204},   {31, 119, 180}, {255, 127, 14},
                            {44, 160, 44}, {148, 103, 189}, {140, 86, 75}};
    return c[i % (sizeof c / sizeof c[0])];
}

std::string number(double v) {
    if (!std::isfinite(v)) return "0";
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.1f", std::round(v * 10) / 10 + 0.0);
    std::string s = buf;
    if (s.size() > 2 && s.compare(s.size() - 2, 2, ".0") == 0) s.resize(s.size() - 2);
    if (s == "-0") s = "0";
    return s;
}

Svg::Svg(double width, double height, const std::string& title) : m_width(width), m_height(height) {
    m_svg = m_doc.append_child("svg");
    m_svg.append_attribute("xmlns") = "http://www.w3.org/2000/svg";
    m_svg.append_attribute("width") = number(width).c_str();
    m_svg.append_attribute("height") = number(height).c_str();
    m_svg.append_attribute("viewBox") = ("0 0 " + number(width) + " " + number(height)).c_str();
    m_svg.append_attribute("font-family") = "DejaVu Sans, sans-serif";
    m_svg.append_child("title").text() = title.c_str();
    rect(m_svg, 0, 0, width, height, "#ffffff");
    text(m_svg, width / 2, 24, title, 16, "middle").append_attribute("font-weight") = "bold";
}

pugi::xml_node Svg::group(pugi::xml_node parent, const std::string& id) {
    auto g = parent.append_child("g");
    g.append_attribute("id") = id.c_str();
    return g;
}

pugi::xml_node Svg::path(pugi::xml_node parent, const std::string& d, const std::string& stroke,
                         double stroke_width, const std::string& fill) {
    auto p = parent.append_child("path");
    p.append_attribute("d") = d.c_str();
    p.append_attribute("stroke") = stroke.c_str();
    p.append_attribute("stroke-width") = number(stroke_width).c_str();
    p.append_attribute("fill") = fill.c_str();
    p.append_attribute("stroke-linecap") = "round";
    p.append_attribute("stroke-linejoin") = "round";
    return p;
}

pugi::xml_node Svg::line(pugi::xml_node parent, double x1, double y1, double x2, double y2,
                         const std::string& stroke, double stroke_width) {
    auto l = parent.append_child("line");
    l.append_attribute("x1") = number(x1).c_str();
    l.append_attribute("y1") = number(y1).c_str();
    l.append_attribute("x2") = number(x2).c_str();
    l.append_attribute("y2") = number(y2).c_str();
    l.append_attribute("stroke") = stroke.c_str();
    l.append_attribute("stroke-width") = number(stroke_width).c_str();
    return l;
}

pugi::xml_node Svg::rect(pugi::xml_node parent, double x, double y, double w, double h,
                         const std::string& fill, const std::string& stroke) {
    auto r = parent.append_child("rect");
    r.append_attribute("x") = number(x).c_str();
    r.append_attribute("y") = number(y).c_str();
    r.append_attribute("width") = number(w).c_str();
    r.append_attribute("height") = number(h).c_str();
    r.append_attribute("fill") = fill.c_str();
    r.append_attribute("stroke") = stroke.c_str();
    return r;
}

pugi::xml_node Svg::circle(pugi::xml_node parent, double cx, double cy, double r,
                           const std::string& fill, const std::string& stroke) {
    auto c = parent.append_child("circle");
    c.append_attribute("cx") = number(cx).c_str();
    c.append_attribute("cy") = number(cy).c_str();
    c.append_attribute("r") = number(r).c_str();
    c.append_attribute("fill") = fill.c_str();
    c.append_attribute("stroke") = stroke.c_str();
    return c;
}

pugi::xml_node Svg::text(pugi::xml_node parent, double x, double y, const std::string& content,
                         double size, const std::string& anchor) {
    auto t = parent.append_child("text");
    t.append_attribute("x") = number(x).c_str();
    t.append_attribute("y") = number(y).c_str();
    t.append_attribute("font-size") = number(size).c_str();
    t.append_attribute("text-anchor") = anchor.c_str();
    t.text() = content.c_str();
    return t;
}

std::string Svg::str() const {
    std::ostringstream out;
    m_doc.save(out, "  ", pugi::format_default | pugi::format_no_declaration);
    return out.str();
}

MapFrame::MapFrame(const graph::RoadGraph& g, double x, double y, double w, double h,
                   std::optional<Extent> extent)
    : m_graph(g) {
    double min_x = std::numeric_limits<double>::infinity(), min_y = min_x, max_x = -min_x,
           max_y = -min_x;
    if (extent) {
        min_x = extent->min_x, min_y = extent->min_y, max_x = extent->max_x, max_y = extent->max_y;
    } else {
        for (std::uint32_t e = 0; e < g.num_edges(); ++e)
            for (auto p : g.shape_xy(graph::EdgeIndex(e))) {
                min_x = std::min(min_x, p.x), max_x = std::max(max_x, p.x);
                min_y = std::min(min_y, p.y), max_y = std::max(max_y, p.y);
            }
    }
    if (!(max_x > min_x)) max_x = min_x + 1;
    if (!(max_y > min_y)) max_y = min_y + 1;
    m_scale = std::min(w / (max_x - min_x), h / (max_y - min_y));
    // what the box shows, the margins the aspect ratio leaves included
    const double cx = (min_x + max_x) / 2, cy = (min_y + max_y) / 2;
    m_extent = {cx - w / m_scale / 2, cy - h / m_scale / 2, cx + w / m_scale / 2,
                cy + h / m_scale / 2};
    // centred in the box
    m_min_x = min_x, m_min_y = min_y;
    m_x0 = x + (w - (max_x - min_x) * m_scale) / 2;
    m_y0 = y + h - (h - (max_y - min_y) * m_scale) / 2;
}

bool MapFrame::shows(graph::EdgeIndex e) const {
    for (auto p : m_graph.shape_xy(e))
        if (p.x >= m_extent.min_x && p.x <= m_extent.max_x && p.y >= m_extent.min_y &&
            p.y <= m_extent.max_y)
            return true;
    return false;
}

std::string MapFrame::edge_path(graph::EdgeIndex e) const {
    std::string d;
    for (auto p : m_graph.shape_xy(e)) {
        d += d.empty() ? "M" : " L";
        d += number(px(p.x)) + " " + number(py(p.y));
    }
    return d;
}

void MapFrame::scale_bar(Svg& svg, pugi::xml_node parent, double x, double y) const {
    // the largest round length (1, 2 or 5 x 10^k metres) that fits in 150 px
    const double max_m = 150 / m_scale;
    double len = std::pow(10.0, std::floor(std::log10(max_m)));
    for (double f : {5.0, 2.0})
        if (len * f <= max_m) {
            len *= f;
            break;
        }
    auto g = svg.group(parent, "scale-bar");
    const double w = len * m_scale;
    svg.rect(g, x, y - 6, w, 6, "#333333");
    svg.text(g, x + w / 2, y - 10, len >= 1000 ? number(len / 1000) + " km" : number(len) + " m",
             11, "middle");
}

std::vector<double> ticks(double lo, double hi, int count) {
    if (!(hi > lo)) return {lo};
    const double raw = (hi - lo) / std::max(count, 1);
    double step = std::pow(10.0, std::floor(std::log10(raw)));
    for (double f : {1.0, 2.0, 5.0, 10.0})
        if (step * f >= raw) {
            step *= f;
            break;
        }
    std::vector<double> out;
    for (double v = std::ceil(lo / step) * step; v <= hi + step * 1e-9; v += step)
        out.push_back(std::abs(v) < step * 1e-9 ? 0.0 : v);
    return out;
}

Axes::Axes(double x, double y, double w, double h, double x_min, double x_max, double y_min,
           double y_max, bool log_y)
    : m_x(x),
      m_y(y),
      m_w(w),
      m_h(h),
      m_x_min(x_min),
      m_x_max(x_max > x_min ? x_max : x_min + 1),
      m_y_min(log_y ? std::log10(std::max(y_min, 1e-300)) : y_min),
      m_y_max(log_y ? std::log10(std::max(y_max, 1e-300)) : y_max),
      m_log_y(log_y) {
    if (!(m_y_max > m_y_min)) m_y_max = m_y_min + 1;
}

double Axes::px(double vx) const { return m_x + (vx - m_x_min) / (m_x_max - m_x_min) * m_w; }

double Axes::py(double vy) const {
    const double v = m_log_y ? std::log10(std::max(vy, 1e-300)) : vy;
    return m_y + m_h - (v - m_y_min) / (m_y_max - m_y_min) * m_h;
}

void Axes::draw(Svg& svg, pugi::xml_node parent, const std::string& x_label,
                const std::string& y_label, bool x_ticks) const {
    auto g = svg.group(parent, "axes");
    svg.line(g, m_x, m_y + m_h, m_x + m_w, m_y + m_h, "#333333", 1);
    svg.line(g, m_x, m_y, m_x, m_y + m_h, "#333333", 1);
    for (double t : x_ticks ? ticks(m_x_min, m_x_max) : std::vector<double>{}) {
        svg.line(g, px(t), m_y + m_h, px(t), m_y + m_h + 4, "#333333", 1);
        std::ostringstream s;
        s << t;
        svg.text(g, px(t), m_y + m_h + 16, s.str(), 10, "middle");
    }
    std::vector<double> y_ticks;
    if (m_log_y) {  // whole decades only
        const double first = std::ceil(m_y_min), last = std::floor(m_y_max);
        const double step = std::max(1.0, std::ceil((last - first) / 5));
        for (double t = first; t <= last; t += step) y_ticks.push_back(t);
    } else {
        y_ticks = ticks(m_y_min, m_y_max, 4);
    }
    for (double t : y_ticks) {
        const double y = m_y + m_h - (t - m_y_min) / (m_y_max - m_y_min) * m_h;
        svg.line(g, m_x - 4, y, m_x, y, "#333333", 1);
        svg.line(g, m_x, y, m_x + m_w, y, "#eeeeee", 1);
        std::ostringstream s;
        if (m_log_y)
            s << "1e" << t;
        else
            s << t;
        svg.text(g, m_x - 6, y + 3, s.str(), 10, "end");
    }
    if (!x_label.empty()) svg.text(g, m_x + m_w / 2, m_y + m_h + 32, x_label, 11, "middle");
    if (!y_label.empty()) {
        auto t = svg.text(g, m_x - 42, m_y + m_h / 2, y_label, 11, "middle");
        t.append_attribute("transform") =
            ("rotate(-90 " + number(m_x - 42) + " " + number(m_y + m_h / 2) + ")").c_str();
    }
}

}  // namespace routepref::plot
