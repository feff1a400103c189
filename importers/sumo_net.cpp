#include "importers/sumo_net.hpp"

#include <expat.h>
#include <proj.h>
#include <zlib.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstring>
#include <exception>
#include <filesystem>
#include <memory>
#include <optional>
#include <unordered_map>
#include <unordered_set>

namespace routepref::importers {

using graph::LonLat;
using graph::XY;

std::size_t inflate_limit(std::size_t compressed_bytes) {
    return std::max<std::size_t>(kInflateFloor, kInflateRatio * compressed_bytes);
}

namespace {
// The error for a gzipped file that inflates past `limit` bytes (inflate_limit).
ParseError inflated_past(const std::string& path, std::size_t limit) {
    return ParseError(path, 0,
                      "inflates past " + std::to_string(limit) + " bytes (" +
                          std::to_string(kInflateRatio) +
                          " times its size, or 256 MiB for small files): refused as a "
                          "decompression bomb");
}
}  // namespace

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
            throw inflated_past(path, limit);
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

// One element's attributes as expat gives them: name, value, name, value, ..., null.
class Attributes {
  public:
    explicit Attributes(const XML_Char** pairs) : m_pairs(pairs) {}
    const char* find(const char* name) const {
        for (auto p = m_pairs; *p; p += 2)
            if (std::strcmp(name, p[0]) == 0) return p[1];
        return nullptr;
    }
    std::string_view operator[](const char* name) const {  // "" when absent
        const char* v = find(name);
        return v ? v : "";
    }
    template <class F>
    void for_each(F f) const {
        for (auto p = m_pairs; *p; p += 2) f(std::string_view(p[0]), std::string_view(p[1]));
    }

  private:
    const XML_Char** m_pairs;
};

// Streams the file through expat, element by element: the network's size in memory is what
// it keeps (the graph, one record per edge id), not a DOM of the whole file (on the 300k-edge
// grid, 309 MB of XML, the DOM took 1.4 GB and reading it 2.6 to 5.5 s).
// SUMO writes <location>, the edges with their lanes, the junctions, then the connections.
// Edges need their junctions (traffic lights, the straight line where a lane has no shape)
// and the projection, so they are finished once the file is read; a connection is read when
// it comes, or at the end if it names an edge not yet seen.
class Reader {
  public:
    Reader(const std::string& path, const SumoNetOptions& options, Diagnostics& diagnostics)
        : m_path(path), m_options(options), m_diag(diagnostics) {}

    graph::RoadGraph read() {
        parse();
        if (!m_projection) {
            m_diag.warn("network has no <location>: not geo-referenced");
            m_projection = std::make_unique<NetProjection>("!", XY{});
        }
        for (const auto& c : m_deferred)
            read_connection(c.line, c.from, c.to, c.from_lane, c.to_lane, c.dir, false);
        graph::RoadGraphBuilder builder;
        for (auto& pending : m_pending) {
            auto& spec = pending.spec;
            spec.traffic_light = m_traffic_lights.count(spec.to_junction) > 0;
            if (pending.straight)
                spec.shape_xy = {junction_xy(spec.from_junction), junction_xy(spec.to_junction)};
            if (pending.length_from_shape) spec.length_m = graph::polyline_length_m(spec.shape_xy);
            // Zero-length edges would make free cycles; SUMO keeps lanes at >= 0.1 m.
            spec.length_m = std::max(spec.length_m, 0.1);
            if (m_projection->valid())
                for (XY p : spec.shape_xy) spec.shape_lonlat.push_back(m_projection->to_lonlat(p));
            builder.add_edge(std::move(spec));
        }
        m_pending = {};
        for (const auto& t : m_transitions) builder.add_transition(t.from, t.to, t.turn);
        auto graph = std::move(builder).build();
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
    // A lane of the normal edge being read: its line and what read_edge needs of it.
    struct Lane {
        std::size_t line = 0;
        std::string index, speed, length, shape;
        bool has_index = false, has_speed = false, has_length = false, allowed = false;
    };
    // The normal edge being read, until its end tag.
    struct OpenEdge {
        std::size_t line = 0;
        EdgeInfo* info = nullptr;
        std::string id, name, from, to, priority, type;
        bool has_priority = false;
        std::vector<Lane> lanes;
    };
    // A kept edge, finished once the junctions and the projection are known.
    struct PendingEdge {
        graph::EdgeSpec spec;
        bool straight = false;           // no lane shape: the line between its junctions
        bool length_from_shape = false;  // no lane length: that line's
    };
    struct Connection {  // one naming an edge not yet seen, read at the end
        std::size_t line;
        std::string from, to, from_lane, to_lane, dir;
    };
    struct Transition {
        graph::EdgeIndex from, to;
        graph::TurnClass turn;
    };
    // Edge ids looked up by the views a connection's attributes give.
    struct Hash {
        using is_transparent = void;
        std::size_t operator()(std::string_view s) const {
            return std::hash<std::string_view>{}(s);
        }
    };

    void parse() {
        gzFile f = gzopen(m_path.c_str(), "rb");
        if (!f) throw ParseError(m_path, 0, "cannot open file");
        std::unique_ptr<gzFile_s, int (*)(gzFile)> file(f, gzclose);
        gzbuffer(f, 1 << 18);
        std::unique_ptr<XML_ParserStruct, void (*)(XML_Parser)> parser(XML_ParserCreate(nullptr),
                                                                       XML_ParserFree);
        if (!parser) throw std::bad_alloc();
        m_parser = parser.get();
        struct Forget {  // line() is 0 once the parser is gone
            XML_Parser& parser;
            ~Forget() { parser = nullptr; }
        } forget{m_parser};
        XML_SetUserData(m_parser, this);
        XML_SetElementHandler(m_parser, &Reader::on_start, &Reader::on_end);
        std::error_code size_error;
        const auto size = std::filesystem::file_size(m_path, size_error);
        const std::size_t limit = inflate_limit(size_error ? 0 : size);
        constexpr int kChunk = 1 << 20;
        std::size_t total = 0;
        for (bool last = false; !last;) {
            void* buffer = XML_GetBuffer(m_parser, kChunk);
            if (!buffer) throw std::bad_alloc();
            const int got = gzread(f, buffer, kChunk);
            if (got < 0) {
                int err = 0;
                throw ParseError(m_path, 0, std::string("cannot read file: ") + gzerror(f, &err));
            }
            total += static_cast<std::size_t>(got);
            if (!gzdirect(f) && total > limit) throw inflated_past(m_path, limit);
            last = got == 0;
            const auto status = XML_ParseBuffer(m_parser, got, last);
            if (m_failure) std::rethrow_exception(m_failure);
            if (status != XML_STATUS_OK) malformed();
        }
        if (!m_saw_net) throw ParseError(m_path, 0, "no <net> element: not a SUMO network");
    }

    [[noreturn]] void malformed() const {
        std::string what =
            std::string("malformed XML: ") + XML_ErrorString(XML_GetErrorCode(m_parser));
        int offset = 0, size = 0;
        if (const char* context = XML_GetInputContext(m_parser, &offset, &size);
            context && offset < size)
            what += " at " + shown(std::string_view(context + offset,
                                                    static_cast<std::size_t>(size - offset))
                                       .substr(0, 16));
        throw ParseError(m_path, XML_GetCurrentLineNumber(m_parser), what);
    }

    // expat's callbacks: an exception stops the parser and is thrown again by parse()
    static void on_start(void* self, const XML_Char* name, const XML_Char** attributes) {
        static_cast<Reader*>(self)->guarded(
            [&](Reader& r) { r.start(std::string_view(name), Attributes(attributes)); });
    }
    static void on_end(void* self, const XML_Char* name) {
        static_cast<Reader*>(self)->guarded([&](Reader& r) { r.end(std::string_view(name)); });
    }
    template <class F>
    void guarded(F f) {
        if (m_failure) return;
        try {
            f(*this);
        } catch (...) {
            m_failure = std::current_exception();
            XML_StopParser(m_parser, XML_FALSE);
        }
    }

    std::size_t line() const { return m_parser ? XML_GetCurrentLineNumber(m_parser) : 0; }

    void start(std::string_view name, const Attributes& a) {
        ++m_depth;
        if (m_depth == 1) {
            if (name != "net") throw ParseError(m_path, 0, "no <net> element: not a SUMO network");
            m_saw_net = true;
        } else if (m_depth == 2) {
            if (name == "edge")
                open_edge(a);
            else if (name == "connection")
                start_connection(a);
            else if (name == "junction")
                read_junction(a);
            else if (name == "location" && !m_projection)
                read_location(a);
        } else if (m_depth == 3 && m_edge && name == "lane") {
            read_lane(a);
        }
    }

    void end(std::string_view name) {
        if (m_depth == 2 && m_edge && name == "edge") {
            read_edge(*m_edge);
            m_edge.reset();
        }
        --m_depth;
    }

    [[noreturn]] void fail(std::size_t at, const std::string& what) const {
        throw ParseError(m_path, at, what);
    }

    double number(std::size_t at, const char* element, const Attributes& a, const char* name,
                  double fallback) const {
        const char* v = a.find(name);
        return v ? parse_double(at, element, name, v) : fallback;
    }

    double parse_double(std::size_t at, const char* element, const char* name,
                        std::string_view s) const {
        double v = 0;
        auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
        if (ec != std::errc() || p != s.data() + s.size() || !std::isfinite(v))
            fail(at, std::string("<") + element + "> attribute " + name + "=" + shown(s) +
                         " is not a number");
        return v;
    }

    std::vector<XY> shape(std::size_t at, const char* element, const char* name,
                          std::string_view s) const {
        std::vector<XY> points;
        for_each_word(s, [&](std::string_view w) {
            const auto comma = w.find(',');
            if (comma == std::string_view::npos)
                fail(at, std::string(name) + " point " + shown(w) + " lacks a comma");
            const auto second = w.find(',', comma + 1);  // a z coordinate may follow
            points.push_back(
                {parse_double(at, element, name, w.substr(0, comma)),
                 parse_double(at, element, name, w.substr(comma + 1, second - comma - 1))});
        });
        return points;
    }

    void read_location(const Attributes& a) {
        const std::string_view offset = a["netOffset"];
        XY off{};
        if (!offset.empty()) {
            auto pts = shape(line(), "location", "netOffset", offset);
            if (pts.size() != 1) fail(line(), "netOffset must be one 'x,y' pair");
            off = pts[0];
        }
        try {
            m_projection = std::make_unique<NetProjection>(std::string(a["projParameter"]), off);
        } catch (const std::runtime_error& e) {
            fail(line(), e.what());
        }
    }

    void read_junction(const Attributes& a) {
        const std::string_view id = a["id"];
        if (a["type"].starts_with("traffic_light")) m_traffic_lights.emplace(id);
        m_junction_xy[std::string(id)] = {number(line(), "junction", a, "x", 0.0),
                                          number(line(), "junction", a, "y", 0.0)};
    }

    XY junction_xy(const std::string& id) const {
        const auto it = m_junction_xy.find(id);
        return it == m_junction_xy.end() ? XY{} : it->second;
    }

    bool allows(const Attributes& lane) const {
        auto has = [&](const char* attr) {
            bool found = false;
            for_each_word(lane[attr], [&](std::string_view w) {
                found = found || w == m_options.vclass || w == "all";
            });
            return found;
        };
        if (lane.find("allow")) return has("allow");
        if (lane.find("disallow")) return !has("disallow");
        return true;
    }

    void open_edge(const Attributes& a) {
        const std::string_view id = a["id"];
        if (id.empty()) fail(line(), "<edge> without id");
        if (id.size() > 1024 || !valid_utf8(id))
            fail(line(), "edge id " + shown(id) + " is not an id (at most 1024 bytes of UTF-8)");
        const auto [at, fresh] = m_edges.try_emplace(std::string(id));
        if (!fresh) fail(line(), "edge " + shown(id) + " is defined twice");
        const std::string_view function = a["function"];
        if (!function.empty() && function != "normal") return;
        m_edge = OpenEdge{line(),
                          &at->second,
                          std::string(id),
                          std::string(a["name"]),
                          std::string(a["from"]),
                          std::string(a["to"]),
                          std::string(a["priority"]),
                          std::string(a["type"]),
                          a.find("priority") != nullptr,
                          {}};
    }

    void read_lane(const Attributes& a) {
        Lane lane;
        lane.line = line();
        lane.allowed = allows(a);
        auto keep = [&](const char* name, std::string& value, bool& has) {
            if (const char* v = a.find(name)) value = v, has = true;
        };
        keep("index", lane.index, lane.has_index);
        if (lane.allowed) {
            keep("speed", lane.speed, lane.has_speed);
            keep("length", lane.length, lane.has_length);
            if (const char* v = a.find("shape")) lane.shape = v;
        }
        m_edge->lanes.push_back(std::move(lane));
    }

    void read_edge(OpenEdge& e) {
        EdgeInfo& info = *e.info;
        const std::string& id = e.id;
        std::vector<bool> lane_ok;
        std::vector<const Lane*> usable;
        for (const Lane& lane : e.lanes) {
            const double index = lane.has_index
                                     ? parse_double(lane.line, "lane", "index", lane.index)
                                     : static_cast<double>(lane_ok.size());
            if (index != static_cast<double>(lane_ok.size()))
                fail(lane.line,
                     "lane index " + std::to_string(index) + " out of order in edge '" + id + "'");
            lane_ok.push_back(lane.allowed);
            if (lane.allowed) usable.push_back(&lane);
        }
        if (lane_ok.empty()) fail(e.line, "edge '" + id + "' has no lanes");
        info.normal = true;
        info.lane_allowed = lane_ok;
        if (usable.empty()) return;

        PendingEdge pending;
        graph::EdgeSpec& spec = pending.spec;
        spec.id = id;
        spec.name = std::move(e.name);
        if (!valid_utf8(spec.name)) {
            m_diag.warn("edge " + shown(id) + ": name " + shown(spec.name) +
                        " is not valid UTF-8, left out");
            spec.name.clear();
        }
        spec.from_junction = std::move(e.from);
        spec.to_junction = std::move(e.to);
        if (spec.from_junction.empty() || spec.to_junction.empty())
            fail(e.line, "edge '" + id + "' lacks from/to");
        spec.lanes = static_cast<int>(usable.size());
        const double priority =
            e.has_priority ? parse_double(e.line, "edge", "priority", e.priority) : 0;
        // found by fuzz_sumo_net: converting 1.2e123 to an int is undefined behaviour
        if (!(std::abs(priority) <= kHighestPriority) || priority != std::floor(priority))
            fail(e.line, "edge " + shown(id) + ": priority " + shown(e.priority) +
                             " is not a whole number from -1000000 to 1000000");
        spec.priority = static_cast<int>(priority);
        if (!e.has_priority) m_diag.warn("edge '" + id + "': no priority, using 0");
        bool known = false;
        spec.road_class = graph::road_class_from_type(e.type, &known);
        if (e.type.empty()) m_diag.warn("edge '" + id + "': no type, road class other");

        for (const Lane* lane : usable) {
            if (!lane->has_speed)
                m_diag.warn("edge '" + id + "': lane without speed, using 13.89 m/s");
            const double speed =
                lane->has_speed ? parse_double(lane->line, "lane", "speed", lane->speed) : 13.89;
            if (speed <= 0) fail(lane->line, "edge " + shown(id) + ": speed must be positive");
            if (speed > kFastest)
                fail(lane->line, "edge " + shown(id) + ": speed " + std::to_string(speed) +
                                     " m/s is faster than any road (at most " +
                                     std::to_string(static_cast<int>(kFastest)) + " m/s)");
            spec.speed_mps = std::max(spec.speed_mps, speed);
        }
        const Lane& first = *usable.front();
        // The middle usable lane's shape, not the edge's: on a two-way road both directions'
        // edges share one centre line, so only the lanes tell the directions apart (a GPS
        // point on the right-hand lanes belongs to this edge, not to its opposite).
        const Lane& middle = *usable[usable.size() / 2];
        spec.shape_xy = shape(middle.line, "lane", "shape", middle.shape);
        if (spec.shape_xy.size() < 2) {
            m_diag.warn("edge '" + id + "': no shape, using the straight line between junctions");
            pending.straight = true;
        }
        if (first.has_length) {
            spec.length_m = parse_double(first.line, "lane", "length", first.length);
        } else {
            m_diag.warn("edge '" + id + "': lane without length, using its shape's length");
            spec.length_m = graph::polyline_length_m(spec.shape_xy);
            pending.length_from_shape = true;
        }
        if (spec.length_m < 0) fail(first.line, "edge '" + id + "': negative length");
        info.index = graph::EdgeIndex(static_cast<std::uint32_t>(m_pending.size()));
        m_pending.push_back(std::move(pending));
    }

    void start_connection(const Attributes& attributes) {
        // one pass over the attributes instead of one search per name
        std::string_view from, to, from_lane, to_lane, dir;
        attributes.for_each([&](std::string_view name, std::string_view value) {
            if (name == "from")
                from = value;
            else if (name == "to")
                to = value;
            else if (name == "fromLane")
                from_lane = value;
            else if (name == "toLane")
                to_lane = value;
            else if (name == "dir")
                dir = value;
        });
        read_connection(line(), from, to, from_lane, to_lane, dir, true);
    }

    // Connections come grouped by their from-edge: remember the last lookup. Null where the
    // file has no such edge (yet).
    const EdgeInfo* lookup(std::string_view id,
                           std::pair<std::string_view, const EdgeInfo*>& last) const {
        if (last.second && last.first == id) return last.second;
        const auto it = m_edges.find(id);
        if (it == m_edges.end()) return nullptr;
        last = {it->first, &it->second};
        return last.second;
    }

    void read_connection(std::size_t at, std::string_view from, std::string_view to,
                         std::string_view from_lane_s, std::string_view to_lane_s,
                         std::string_view dir, bool may_wait) {
        const EdgeInfo* a = lookup(from, m_last_from);
        const EdgeInfo* b = lookup(to, m_last_to);
        if (!a || !b) {
            if (may_wait) {
                m_deferred.push_back({at, std::string(from), std::string(to),
                                      std::string(from_lane_s), std::string(to_lane_s),
                                      std::string(dir)});
                return;
            }
            fail(at, std::string("connection ") + (a ? "to" : "from") + " unknown edge " +
                         shown(a ? to : from));
        }
        if (from == to && a == b && a->normal)
            fail(at, "connection from edge " + shown(from) + " to itself");
        if (!a->normal || !b->normal) return;  // internal lanes
        const double from_lane =
            from_lane_s.empty() ? -1 : parse_double(at, "connection", "fromLane", from_lane_s);
        const double to_lane =
            to_lane_s.empty() ? -1 : parse_double(at, "connection", "toLane", to_lane_s);
        if (from_lane < 0 || from_lane >= a->lane_allowed.size())
            fail(at, "connection from '" + std::string(from) + "': no lane " + shown(from_lane_s));
        if (to_lane < 0 || to_lane >= b->lane_allowed.size())
            fail(at, "connection to '" + std::string(to) + "': no lane " + shown(to_lane_s));
        if (!a->lane_allowed[static_cast<std::size_t>(from_lane)] ||
            !b->lane_allowed[static_cast<std::size_t>(to_lane)] || !a->index.valid() ||
            !b->index.valid())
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
        m_transitions.push_back({a->index, b->index, turn});
    }

    std::string m_path;
    const SumoNetOptions& m_options;
    Diagnostics& m_diag;
    XML_Parser m_parser = nullptr;
    std::exception_ptr m_failure;
    int m_depth = 0;
    bool m_saw_net = false;
    std::unique_ptr<NetProjection> m_projection;  // from the first <location>
    std::unordered_set<std::string> m_traffic_lights;
    std::unordered_map<std::string, XY> m_junction_xy;
    // Every edge of the file by id (nodes: the keys' views stay valid).
    std::unordered_map<std::string, EdgeInfo, Hash, std::equal_to<>> m_edges;
    std::pair<std::string_view, const EdgeInfo*> m_last_from{}, m_last_to{};
    std::optional<OpenEdge> m_edge;
    std::vector<PendingEdge> m_pending;  // the kept edges, in file order (their indices)
    std::vector<Transition> m_transitions;
    std::vector<Connection> m_deferred;
};

}  // namespace

graph::RoadGraph read_sumo_net(const std::string& path, const SumoNetOptions& options,
                               Diagnostics& diagnostics) {
    return Reader(path, options, diagnostics).read();
}

}  // namespace routepref::importers
