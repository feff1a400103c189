#include "importers/sumo_net.hpp"

#include <proj.h>
#include <zlib.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <memory>
#include <pugixml.hpp>
#include <unordered_map>
#include <unordered_set>

namespace routepref::importers {

using graph::LonLat;
using graph::XY;

std::size_t inflate_limit(std::size_t compressed_bytes) {
    return std::max<std::size_t>(kInflateFloor, kInflateRatio * compressed_bytes);
}

std::string read_maybe_gzipped(const std::string& path) {
    std::FILE* raw = std::fopen(path.c_str(), "rb");
    if (!raw) throw ParseError(path, 0, "cannot open file");
    unsigned char magic[2] = {0, 0};
    const bool gzipped = std::fread(magic, 1, 2, raw) == 2 && magic[0] == 0x1f && magic[1] == 0x8b;
    std::fseek(raw, 0, SEEK_END);
    const long size = std::ftell(raw);
    std::fseek(raw, 0, SEEK_SET);
    std::string data;
    if (!gzipped) {  // one read into a buffer of the right size
        data.resize(static_cast<std::size_t>(std::max(0L, size)));
        const std::size_t got = std::fread(data.data(), 1, data.size(), raw);
        std::fclose(raw);
        if (got != data.size()) throw ParseError(path, 0, "cannot read file");
        return data;
    }
    std::fclose(raw);
    gzFile f = gzopen(path.c_str(), "rb");
    if (!f) throw ParseError(path, 0, "cannot open file");
    gzbuffer(f, 1 << 18);
    const std::size_t limit = inflate_limit(static_cast<std::size_t>(std::max(0L, size)));
    data.reserve(std::min(limit, static_cast<std::size_t>(size) * 8));  // typical XML ratio
    char buffer[1 << 16];
    int n;
    while ((n = gzread(f, buffer, sizeof buffer)) > 0) {
        if (data.size() + static_cast<std::size_t>(n) > limit) {
            gzclose(f);
            throw ParseError(path, 0,
                             "inflates past " + std::to_string(limit) + " bytes (" +
                                 std::to_string(kInflateRatio) +
                                 " times its size, or 256 MiB for small files): refused as a "
                                 "decompression bomb");
        }
        data.append(buffer, static_cast<std::size_t>(n));
    }
    int err = 0;
    const char* msg = gzerror(f, &err);
    const std::string error = (n < 0 || err < 0) ? std::string(msg) : std::string();
    gzclose(f);
    if (!error.empty()) throw ParseError(path, 0, "cannot read file: " + error);
    return data;
}

namespace {

// Maps byte offsets in the document to 1-based line numbers. Built only when an error is
// reported (from a fresh read of the file: in-place parsing overwrites the buffer), so the
// happy path pays nothing for it.
std::size_t line_of(const std::string& path, std::ptrdiff_t offset) {
    return offset < 0 ? 0 : line_at_offset(read_maybe_gzipped(path), offset);
}

// Splits on ASCII whitespace without allocating.
template <class F>
void for_each_word(std::string_view s, F&& f) {
    std::size_t i = 0;
    while (i < s.size()) {
        while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
        std::size_t j = i;
        while (j < s.size() && !std::isspace(static_cast<unsigned char>(s[j]))) ++j;
        if (j > i) f(s.substr(i, j - i));
        i = j;
    }
}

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
            throw std::runtime_error("PROJ cannot use projParameter " + shown(proj_parameter));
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
        pugi::xml_document doc;
        // Plain files go straight to pugixml (its own buffered read is the fastest path);
        // gzipped ones are inflated first. Either way the DOM's strings live in `doc`.
        const bool gzipped = m_path.ends_with(".gz");
        if (gzipped) m_text = read_maybe_gzipped(m_path);
        const auto result =
            gzipped ? doc.load_buffer_inplace(m_text.data(), m_text.size(), pugi::parse_default)
                    : doc.load_file(m_path.c_str(), pugi::parse_default);
        if (result.status == pugi::status_file_not_found || result.status == pugi::status_io_error)
            throw ParseError(m_path, 0, "cannot open file");
        if (!result)
            throw ParseError(m_path, line_of(m_path, result.offset),
                             std::string("malformed XML: ") + result.description());
        const pugi::xml_node net = doc.child("net");
        if (!net) throw ParseError(m_path, 0, "no <net> element: not a SUMO network");

        read_location(net);
        for (pugi::xml_node j : net.children("junction")) {
            const std::string type = j.attribute("type").value();
            if (type.starts_with("traffic_light"))
                m_traffic_lights.insert(j.attribute("id").value());
            m_junction_xy[j.attribute("id").value()] = {number(j, "x", 0.0), number(j, "y", 0.0)};
        }
        m_edges.reserve(static_cast<std::size_t>(
            std::distance(net.children("edge").begin(), net.children("edge").end())));
        for (pugi::xml_node e : net.children("edge")) read_edge(e);
        for (pugi::xml_node c : net.children("connection")) read_connection(c);
        auto graph = std::move(m_builder).build();
        if (graph.num_edges() == 0)
            throw ParseError(m_path, 0,
                             "no edges that vehicle class '" + m_options.vclass + "' may use");
        return graph;
    }

  private:
    // What the reader knows of each edge of the file (kept in m_edges, keyed by id).
    struct EdgeInfo {
        bool normal = false;             // not internal, crossing or walking area
        std::vector<bool> lane_allowed;  // normal edges: which lanes the class may use
        graph::EdgeIndex index;          // valid when the edge was kept
    };

    std::size_t line(pugi::xml_node n) const { return line_of(m_path, n.offset_debug()); }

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
            fail(n, std::string("<") + n.name() + "> attribute " + name + "=" + shown(s) +
                        " is not a number");
        return v;
    }

    std::vector<XY> shape(pugi::xml_node n, const char* name) const {
        std::vector<XY> points;
        for_each_word(n.attribute(name).value(), [&](std::string_view w) {
            const auto comma = w.find(',');
            if (comma == std::string_view::npos)
                fail(n, std::string(name) + " point " + shown(w) + " lacks a comma");
            const auto second = w.find(',', comma + 1);  // a z coordinate may follow
            points.push_back({parse_double(n, name, w.substr(0, comma)),
                              parse_double(n, name, w.substr(comma + 1, second - comma - 1))});
        });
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
            m_projection =
                std::make_unique<NetProjection>(loc.attribute("projParameter").value(), off);
        } catch (const std::runtime_error& e) {
            fail(loc, e.what());
        }
    }

    bool allows(pugi::xml_node lane) const {
        auto has = [&](const char* attr) {
            bool found = false;
            for_each_word(lane.attribute(attr).value(), [&](std::string_view w) {
                found = found || w == m_options.vclass || w == "all";
            });
            return found;
        };
        if (lane.attribute("allow")) return has("allow");
        if (lane.attribute("disallow")) return !has("disallow");
        return true;
    }

    void read_edge(pugi::xml_node e) {
        const std::string_view id_view = e.attribute("id").value();
        if (id_view.empty()) fail(e, "<edge> without id");
        if (id_view.size() > 1024 || !valid_utf8(id_view))
            fail(e, "edge id " + shown(id_view) + " is not an id (at most 1024 bytes of UTF-8)");
        const auto [at, fresh] = m_edges.try_emplace(id_view);
        if (!fresh) fail(e, "edge " + shown(id_view) + " is defined twice");
        EdgeInfo& info = at->second;
        const std::string_view function = e.attribute("function").value();
        if (!function.empty() && function != "normal") return;
        const std::string id(id_view);

        std::vector<bool> lane_ok;
        std::vector<pugi::xml_node> usable;
        for (pugi::xml_node lane : e.children("lane")) {
            const double index = number(lane, "index", static_cast<double>(lane_ok.size()));
            if (index != static_cast<double>(lane_ok.size()))
                fail(lane,
                     "lane index " + std::to_string(index) + " out of order in edge '" + id + "'");
            lane_ok.push_back(allows(lane));
            if (lane_ok.back()) usable.push_back(lane);
        }
        if (lane_ok.empty()) fail(e, "edge '" + id + "' has no lanes");
        info.normal = true;
        info.lane_allowed = lane_ok;
        if (usable.empty()) return;

        graph::EdgeSpec spec;
        spec.id = id;
        spec.name = e.attribute("name").value();
        if (!valid_utf8(spec.name)) {
            m_diag.warn("edge " + shown(id) + ": name " + shown(spec.name) +
                        " is not valid UTF-8, left out");
            spec.name.clear();
        }
        spec.from_junction = e.attribute("from").value();
        spec.to_junction = e.attribute("to").value();
        if (spec.from_junction.empty() || spec.to_junction.empty())
            fail(e, "edge '" + id + "' lacks from/to");
        spec.lanes = static_cast<int>(usable.size());
        const double priority = number(e, "priority", 0);
        // found by fuzz_sumo_net: converting 1.2e123 to an int is undefined behaviour
        if (!(std::abs(priority) <= kHighestPriority) || priority != std::floor(priority))
            fail(e, "edge " + shown(id) + ": priority " + shown(e.attribute("priority").value()) +
                        " is not a whole number from -1000000 to 1000000");
        spec.priority = static_cast<int>(priority);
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
            if (speed <= 0) fail(lane, "edge " + shown(id) + ": speed must be positive");
            if (speed > kFastest)
                fail(lane, "edge " + shown(id) + ": speed " + std::to_string(speed) +
                               " m/s is faster than any road (at most " +
                               std::to_string(static_cast<int>(kFastest)) + " m/s)");
            spec.speed_mps = std::max(spec.speed_mps, speed);
        }
        const pugi::xml_node first = usable.front();
        // The middle usable lane's shape, not the edge's: on a two-way road both directions'
        // edges share one centre line, so only the lanes tell the directions apart (a GPS
        // point on the right-hand lanes belongs to this edge, not to its opposite).
        spec.shape_xy = shape(usable[usable.size() / 2], "shape");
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
        info.index = m_builder.add_edge(std::move(spec));
    }

    // Connections come grouped by their from-edge: remember the last lookup.
    const EdgeInfo& lookup(pugi::xml_node c, std::string_view id, const char* role,
                           std::pair<std::string_view, const EdgeInfo*>& last) {
        if (last.second && last.first == id) return *last.second;
        const auto it = m_edges.find(id);
        if (it == m_edges.end())
            fail(c, std::string("connection ") + role + " unknown edge " + shown(id));
        last = {id, &it->second};
        return it->second;
    }

    void read_connection(pugi::xml_node c) {
        // one pass over the attributes instead of one search per name
        std::string_view from, to, from_lane_s, to_lane_s, dir;
        for (pugi::xml_attribute a : c.attributes()) {
            const std::string_view name = a.name();
            if (name == "from")
                from = a.value();
            else if (name == "to")
                to = a.value();
            else if (name == "fromLane")
                from_lane_s = a.value();
            else if (name == "toLane")
                to_lane_s = a.value();
            else if (name == "dir")
                dir = a.value();
        }
        const EdgeInfo& a = lookup(c, from, "from", m_last_from);
        const EdgeInfo& b = lookup(c, to, "to", m_last_to);
        if (from == to && &a == &b && a.normal)
            fail(c, "connection from edge " + shown(from) + " to itself");
        if (!a.normal || !b.normal) return;  // internal lanes
        const double from_lane =
            from_lane_s.empty() ? -1 : parse_double(c, "fromLane", from_lane_s);
        const double to_lane = to_lane_s.empty() ? -1 : parse_double(c, "toLane", to_lane_s);
        if (from_lane < 0 || from_lane >= a.lane_allowed.size())
            fail(c, "connection from '" + std::string(from) + "': no lane " + shown(from_lane_s));
        if (to_lane < 0 || to_lane >= b.lane_allowed.size())
            fail(c, "connection to '" + std::string(to) + "': no lane " + shown(to_lane_s));
        if (!a.lane_allowed[static_cast<std::size_t>(from_lane)] ||
            !b.lane_allowed[static_cast<std::size_t>(to_lane)] || !a.index.valid() ||
            !b.index.valid())
            return;
        graph::TurnClass turn = graph::TurnClass::straight;
        if (dir == "l" || dir == "L")
            turn = graph::TurnClass::left;
        else if (dir == "r" || dir == "R")
            turn = graph::TurnClass::right;
        else if (dir == "t")
            turn = graph::TurnClass::uturn;
        else if (dir != "s") {
            m_diag.warn("connection '" + std::string(from) + "' -> '" + std::string(to) +
                        "': dir " + shown(dir) + ", read as straight");
        }
        m_builder.add_transition(a.index, b.index, turn);
    }

    std::string m_path;
    const SumoNetOptions& m_options;
    Diagnostics& m_diag;
    std::string m_text;
    std::unique_ptr<NetProjection> m_projection;
    std::unordered_set<std::string> m_traffic_lights;
    std::unordered_map<std::string, XY> m_junction_xy;
    // Every edge of the file by id (views into the DOM, which outlives the map).
    std::unordered_map<std::string_view, EdgeInfo> m_edges;
    std::pair<std::string_view, const EdgeInfo*> m_last_from{}, m_last_to{};
    graph::RoadGraphBuilder m_builder;
};

}  // namespace

graph::RoadGraph read_sumo_net(const std::string& path, const SumoNetOptions& options,
                               Diagnostics& diagnostics) {
    return Reader(path, options, diagnostics).read();
}

}  // namespace routepref::importers
