#pragma once
// Hand-drawn graphs for tests, written as text.
#include <charconv>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "graph/geometry.hpp"
#include "graph/road_graph.hpp"

namespace routepref::testing {

inline double parse_number(std::string_view s, int line) {
    double v = 0;
    auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec != std::errc() || p != s.data() + s.size())
        throw std::runtime_error("tiny graph line " + std::to_string(line) + ": '" +
                                 std::string(s) + "' is not a number");
    return v;
}

// A small text format for hand-drawn test graphs, one statement per line:
//   junction NAME X Y                 (metres)
//   edge ID FROM TO [speed=M/S] [lanes=N] [class=NAME] [priority=N] [light=0|1] [length=M]
//   turn FROM_EDGE TO_EDGE [straight|left|right|uturn]   (class from geometry if omitted)
// '#' starts a comment. Length defaults to the straight-line distance. Throws
// std::runtime_error naming the line on any error.
inline graph::RoadGraph parse_tiny_graph(std::string_view text) {
    using namespace graph;
    std::unordered_map<std::string, XY> junctions;
    std::unordered_map<std::string, std::vector<XY>> shapes;  // for the turn angles
    RoadGraphBuilder builder;
    struct Turn {
        std::string from, to, cls;
        int line;
    };
    std::vector<Turn> turns;
    std::istringstream in{std::string(text)};
    std::string raw;
    int line = 0;
    auto fail = [&](const std::string& what) {
        throw std::runtime_error("tiny graph line " + std::to_string(line) + ": " + what);
    };
    while (std::getline(in, raw)) {
        ++line;
        raw = raw.substr(0, raw.find('#'));
        std::istringstream words(raw);
        std::vector<std::string> w;
        for (std::string s; words >> s;) w.push_back(s);
        if (w.empty()) continue;
        if (w[0] == "junction") {
            if (w.size() != 4) fail("expected 'junction NAME X Y'");
            junctions[w[1]] = {parse_number(w[2], line), parse_number(w[3], line)};
        } else if (w[0] == "edge") {
            if (w.size() < 4) fail("expected 'edge ID FROM TO [key=value...]'");
            if (!junctions.count(w[2]) || !junctions.count(w[3])) fail("unknown junction");
            EdgeSpec e;
            e.id = w[1];
            e.from_junction = w[2];
            e.to_junction = w[3];
            e.shape_xy = {junctions[w[2]], junctions[w[3]]};
            e.length_m = polyline_length_m(e.shape_xy);
            e.speed_mps = 13.89;
            for (std::size_t i = 4; i < w.size(); ++i) {
                const auto eq = w[i].find('=');
                if (eq == std::string::npos) fail("expected key=value, got '" + w[i] + "'");
                const std::string key = w[i].substr(0, eq), value = w[i].substr(eq + 1);
                if (key == "speed")
                    e.speed_mps = parse_number(value, line);
                else if (key == "lanes")
                    e.lanes = static_cast<int>(parse_number(value, line));
                else if (key == "priority")
                    e.priority = static_cast<int>(parse_number(value, line));
                else if (key == "light")
                    e.traffic_light = parse_number(value, line) != 0;
                else if (key == "length")
                    e.length_m = parse_number(value, line);
                else if (key == "class") {
                    bool known = false;
                    e.road_class = road_class_from_type(value, &known);
                    if (!known && value != "other") fail("unknown road class '" + value + "'");
                } else
                    fail("unknown key '" + key + "'");
            }
            shapes[e.id] = e.shape_xy;
            try {
                builder.add_edge(std::move(e));
            } catch (const std::invalid_argument& ex) {
                fail(ex.what());
            }
        } else if (w[0] == "turn") {
            if (w.size() != 3 && w.size() != 4) fail("expected 'turn FROM TO [class]'");
            turns.push_back({w[1], w[2], w.size() == 4 ? w[3] : "", line});
        } else {
            fail("unknown statement '" + w[0] + "'");
        }
    }
    // Transitions are resolved after all edges so that a file may list them in any order.
    for (const auto& t : turns) {
        line = t.line;
        auto from = builder.find_edge(t.from), to = builder.find_edge(t.to);
        if (!from || !to) fail("turn between unknown edges");
        const double angle = turn_angle_deg(shapes[t.from], shapes[t.to]);
        TurnClass cls = turn_class_from_angle(angle);
        if (t.cls == "straight")
            cls = TurnClass::straight;
        else if (t.cls == "left")
            cls = TurnClass::left;
        else if (t.cls == "right")
            cls = TurnClass::right;
        else if (t.cls == "uturn")
            cls = TurnClass::uturn;
        else if (!t.cls.empty())
            fail("unknown turn class '" + t.cls + "'");
        builder.add_transition(*from, *to, cls, angle);
    }
    return std::move(builder).build();
}

}  // namespace routepref::testing
