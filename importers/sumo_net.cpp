#include "importers/sumo_net.hpp"

#include <proj.h>
#include <zlib.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <memory>
#include <pugixml.hpp>
#include <sstream>
#include <unordered_map>
#include <unordered_set>

namespace routepref::importers {

using graph::LonLat;
using graph::XY;

std::string read_maybe_gzipped(const std::string& path) {
    gzFile f = gzopen(path.c_str(), "rb");  // reads plain files unchanged
    if (!f) throw ParseError(path, 0, "cannot open file");
    std::string data;
    char buffer[1 << 16];
    int n;
    while ((n = gzread(f, buffer, sizeof buffer)) > 0) data.append(buffer, n);
    int err = 0;
    const char* msg = gzerror(f, &err);
    const std::string error = (n < 0 || err < 0) ? std::string(msg) : std::string();
    gzclose(f);
    if (!error.empty()) throw ParseError(path, 0, "cannot read file: " + error);
    return data;
}

namespace {

// Maps byte offsets in the document to 1-based line numbers.
class LineIndex {
public:
    explicit LineIndex(const std::string& text) {
        for (std::size_t i = 0; i < text.size(); ++i)
            if (text[i] == '\n') m_newlines.push_back(i);
    }
    std::size_t line_of(std::ptrdiff_t offset) const {
        if (offset < 0) return 0;
        return static_cast<std::size_t>(std::lower_bound(m_newlines.begin(), m_newlines.end(),
                                                         static_cast<std::size_t>(offset)) -
                                        m_newlines.begin()) +
               1;
    }

private:
    std::vector<std::size_t> m_newlines;
};

// Geo-reference of a SUMO network: net = projected + netOffset; projected -> lon/lat by PROJ.
class NetProjection {
public:
    NetProjection(const std::string& proj_parameter, XY offset) : m_offset(offset) {
        if (proj_parameter.empty() || proj_parameter == "!") return;
        m_ctx = proj_context_create();
        m_pj = proj_create(m_ctx, proj_parameter.c_str());
        if (!m_pj) {
            proj_context_destroy(m_ctx);
            m_ctx = nullptr;
            throw std::runtime_error("PROJ cannot use projParameter '" + proj_parameter + "'");
        }
    }
    ~NetProjection() {
        if (m_pj) proj_destroy(m_pj);
        if (m_ctx) proj_context_destroy(m_ctx);
    }
    NetProjection(const NetProjection&) = delete;
    NetProjection& operator=(const NetProjection&) = delete;

    bool valid() const { return m_pj != nullptr; }
    LonLat to_lonlat(XY p) const {
        PJ_COORD c = proj_coord(p.x - m_offset.x, p.y - m_offset.y, 0, 0);
        PJ_COORD r = proj_trans(m_pj, PJ_INV, c);
        return {proj_todeg(r.lp.lam), proj_todeg(r.lp.phi)};
    }

private:
    XY m_offset;
    PJ_CONTEXT* m_ctx = nullptr;
    PJ* m_pj = nullptr;
};

class Reader {
public:
    Reader(const std::string& path, const SumoNetOptions& options, Diagnostics& diagnostics)
        : m_path(path), m_options(options), m_diag(diagnostics) {}

    graph::RoadGraph read() {
        m_text = read_maybe_gzipped(m_path);
        m_lines = std::make_unique<LineIndex>(m_text);
        pugi::xml_document doc;
        const auto result =
            doc.load_buffer_inplace(m_text.data(), m_text.size(), pugi::parse_default);
        if (!result)
            throw ParseError(m_path, m_lines->line_of(result.offset),
                             std::string("malformed XML: ") + result.description());
        const pugi::xml_node net = doc.child("net");
        if (!net) throw ParseError(m_path, 0, "no <net> element: not a SUMO network");

        read_location(net);
        for (pugi::xml_node j : net.children("junction")) {
            const std::string type = j.attribute("type").value();
            if (type.starts_with("traffic_light")) m_traffic_lights.insert(j.attribute("id").value());
            m_junction_xy[j.attribute("id").value()] = {number(j, "x", 0.0), number(j, "y", 0.0)};
        }
        for (pugi::xml_node e : net.children("edge")) read_edge(e);
        for (pugi::xml_node c : net.children("connection")) read_connection(c);
        return std::move(m_builder).build();
    }

private:
    std::size_t line(pugi::xml_node n) const { return m_lines->line_of(n.offset_debug()); }

    [[noreturn]] void fail(pugi::xml_node n, const std::string& what) const {
        throw ParseError(m_path, line(n), what);
    }

    double number(pugi::xml_node n, const char* name, double fallback) const {
        const pugi::xml_attribute a = n.attribute(name);
        if (!a) return fallback;
        return parse_double(n, name, a.value());
    }

    double parse_double(pugi::xml_node n, const char* name, std::string_view s) const {
        double v = 0;
        auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
        if (ec != std::errc() || p != s.data() + s.size() || !std::isfinite(v))
            fail(n, std::string("<") + n.name() + "> attribute " + name + "=\"" +
                        std::string(s) + "\" is not a number");
        return v;
    }

    std::vector<XY> shape(pugi::xml_node n, const char* name) const {
        std::vector<XY> points;
        std::istringstream words(n.attribute(name).value());
        for (std::string w; words >> w;) {
            const auto comma = w.find(',');
            if (comma == std::string::npos) fail(n, std::string(name) + " point '" + w + "' lacks a comma");
            const auto second = w.find(',', comma + 1);  // a z coordinate may follow
            points.push_back({parse_double(n, name, std::string_view(w).substr(0, comma)),
                              parse_double(n, name,
                                           std::string_view(w).substr(comma + 1, second - comma - 1))});
        }
        return points;
    }

    void read_location(pugi::xml_node net) {
        const pugi::xml_node loc = net.child("location");
        if (!loc) {
            m_diag.warn("network has no <location>: not geo-referenced");
            m_projection = std::make_unique<NetProjection>("!", XY{});
            return;
        }
        const std::string offset = loc.attribute("netOffset").value();
        XY off{};
        if (!offset.empty()) {
            auto pts = shape(loc, "netOffset");
            if (pts.size() != 1) fail(loc, "netOffset must be one 'x,y' pair");
            off = pts[0];
        }
        try {
            m_projection = std::make_unique<NetProjection>(loc.attribute("projParameter").value(), off);
        } catch (const std::runtime_error& e) {
            fail(loc, e.what());
        }
    }

    bool allows(pugi::xml_node lane) const {
        auto has = [&](const char* attr) {
            std::istringstream words(lane.attribute(attr).value());
            for (std::string w; words >> w;)
                if (w == m_options.vclass || w == "all") return true;
            return false;
        };
        if (lane.attribute("allow")) return has("allow");
        if (lane.attribute("disallow")) return !has("disallow");
        return true;
    }

    void read_edge(pugi::xml_node e) {
        const std::string id = e.attribute("id").value();
        if (id.empty()) fail(e, "<edge> without id");
        m_known_edges.insert(id);
        const std::string function = e.attribute("function").value();
        if (!function.empty() && function != "normal") return;

        std::vector<bool> lane_ok;
        std::vector<pugi::xml_node> usable;
        for (pugi::xml_node lane : e.children("lane")) {
            const double index = number(lane, "index", static_cast<double>(lane_ok.size()));
            if (index != static_cast<double>(lane_ok.size()))
                fail(lane, "lane index " + std::to_string(index) + " out of order in edge '" + id + "'");
            lane_ok.push_back(allows(lane));
            if (lane_ok.back()) usable.push_back(lane);
        }
        if (lane_ok.empty()) fail(e, "edge '" + id + "' has no lanes");
        m_lanes_allowed[id] = lane_ok;
        if (usable.empty()) return;

        graph::EdgeSpec spec;
        spec.id = id;
        spec.from_junction = e.attribute("from").value();
        spec.to_junction = e.attribute("to").value();
        if (spec.from_junction.empty() || spec.to_junction.empty())
            fail(e, "edge '" + id + "' lacks from/to");
        spec.lanes = static_cast<int>(usable.size());
        spec.priority = static_cast<int>(number(e, "priority", 0));
        if (!e.attribute("priority")) m_diag.warn("edge '" + id + "': no priority, using 0");
        const std::string type = e.attribute("type").value();
        bool known = false;
        spec.road_class = graph::road_class_from_type(type, &known);
        if (type.empty()) m_diag.warn("edge '" + id + "': no type, road class other");
        spec.traffic_light = m_traffic_lights.count(spec.to_junction) > 0;

        for (pugi::xml_node lane : usable) {
            if (!lane.attribute("speed")) {
                m_diag.warn("edge '" + id + "': lane without speed, using 13.89 m/s");
            }
            const double speed = number(lane, "speed", 13.89);
            if (speed <= 0) fail(lane, "edge '" + id + "': speed must be positive");
            spec.speed_mps = std::max(spec.speed_mps, speed);
        }
        const pugi::xml_node first = usable.front();
        spec.shape_xy = e.attribute("shape") ? shape(e, "shape") : shape(first, "shape");
        if (spec.shape_xy.size() < 2) {
            m_diag.warn("edge '" + id + "': no shape, using the straight line between junctions");
            spec.shape_xy = {m_junction_xy[spec.from_junction], m_junction_xy[spec.to_junction]};
        }
        if (first.attribute("length")) {
            spec.length_m = number(first, "length", 0);
        } else {
            m_diag.warn("edge '" + id + "': lane without length, using its shape's length");
            spec.length_m = graph::polyline_length_m(spec.shape_xy);
        }
        if (spec.length_m < 0) fail(first, "edge '" + id + "': negative length");
        // Zero-length edges would make free cycles; SUMO keeps lanes at >= 0.1 m.
        spec.length_m = std::max(spec.length_m, 0.1);
        if (m_projection->valid())
            for (XY p : spec.shape_xy) spec.shape_lonlat.push_back(m_projection->to_lonlat(p));
        m_builder.add_edge(std::move(spec));
    }

    void read_connection(pugi::xml_node c) {
        const std::string from = c.attribute("from").value(), to = c.attribute("to").value();
        if (!m_known_edges.count(from)) fail(c, "connection from unknown edge '" + from + "'");
        if (!m_known_edges.count(to)) fail(c, "connection to unknown edge '" + to + "'");
        auto fl = m_lanes_allowed.find(from), tl = m_lanes_allowed.find(to);
        if (fl == m_lanes_allowed.end() || tl == m_lanes_allowed.end()) return;  // internal
        const double from_lane = number(c, "fromLane", -1), to_lane = number(c, "toLane", -1);
        if (from_lane < 0 || from_lane >= fl->second.size())
            fail(c, "connection from '" + from + "': no lane " + c.attribute("fromLane").value());
        if (to_lane < 0 || to_lane >= tl->second.size())
            fail(c, "connection to '" + to + "': no lane " + c.attribute("toLane").value());
        if (!fl->second[static_cast<std::size_t>(from_lane)] ||
            !tl->second[static_cast<std::size_t>(to_lane)])
            return;
        const auto a = m_builder.find_edge(from), b = m_builder.find_edge(to);
        if (!a || !b) return;
        const std::string dir = c.attribute("dir").value();
        graph::TurnClass turn = graph::TurnClass::straight;
        if (dir == "l" || dir == "L") turn = graph::TurnClass::left;
        else if (dir == "r" || dir == "R") turn = graph::TurnClass::right;
        else if (dir == "t") turn = graph::TurnClass::uturn;
        else if (dir != "s") {
            m_diag.warn("connection '" + from + "' -> '" + to + "': dir '" + dir +
                        "', read as straight");
        }
        m_builder.add_transition(*a, *b, turn);
    }

    std::string m_path;
    const SumoNetOptions& m_options;
    Diagnostics& m_diag;
    std::string m_text;
    std::unique_ptr<LineIndex> m_lines;
    std::unique_ptr<NetProjection> m_projection;
    std::unordered_set<std::string> m_traffic_lights;
    std::unordered_map<std::string, XY> m_junction_xy;
    std::unordered_set<std::string> m_known_edges;
    std::unordered_map<std::string, std::vector<bool>> m_lanes_allowed;  // normal edges only
    graph::RoadGraphBuilder m_builder;
};

}  // namespace

graph::RoadGraph read_sumo_net(const std::string& path, const SumoNetOptions& options,
                               Diagnostics& diagnostics) {
    return Reader(path, options, diagnostics).read();
}

}  // namespace routepref::importers
