#include "importers/osm_reader.hpp"

#include <expat.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <climits>
#include <cmath>
#include <iostream>
#include <map>
#include <numbers>
#include <osmium/handler.hpp>
#include <osmium/handler/node_locations_for_ways.hpp>
#include <osmium/index/map/flex_mem.hpp>
#include <osmium/io/any_input.hpp>
#include <osmium/io/error.hpp>
#include <osmium/visitor.hpp>
#include <set>
#include <unordered_map>
#include <unordered_set>

#include "importers/sumo_net.hpp"  // read_maybe_gzipped

namespace routepref::importers {

using graph::LonLat;
using graph::RoadClass;

namespace {

// Class defaults from SUMO's netconvert typemap: speed (m/s), lanes per direction, priority.
struct ClassDefaults {
    double speed;
    int lanes;
    int priority;
};
ClassDefaults defaults_for(std::string_view highway) {
    static const std::map<std::string_view, ClassDefaults> kTable = {
        {"motorway", {39.44, 2, 14}},      {"trunk", {27.78, 2, 13}},
        {"primary", {27.78, 2, 12}},       {"secondary", {27.78, 1, 11}},
        {"tertiary", {22.22, 1, 10}},      {"motorway_link", {22.22, 1, 9}},
        {"trunk_link", {22.22, 1, 8}},     {"primary_link", {22.22, 1, 7}},
        {"secondary_link", {22.22, 1, 6}}, {"tertiary_link", {22.22, 1, 5}},
        {"unclassified", {13.89, 1, 4}},   {"residential", {13.89, 1, 3}},
        {"living_street", {2.78, 1, 2}},   {"service", {5.56, 1, 1}},
        {"road", {13.89, 1, 1}},
    };
    const auto it = kTable.find(highway);
    return it == kTable.end() ? ClassDefaults{13.89, 1, 0} : it->second;
}

bool is_car_highway(std::string_view h) { return defaults_for(h).priority > 0 || h == "road"; }

std::optional<double> number_prefix(std::string_view s, std::size_t* used) {
    double v = 0;
    auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec != std::errc() || !std::isfinite(v)) return std::nullopt;  // nor "nan" or "inf"
    *used = static_cast<std::size_t>(p - s.data());
    return v;
}

struct OsmWay {
    std::int64_t id;
    std::vector<std::int64_t> nodes;
    std::vector<LonLat> coords;
    std::string highway;
    std::string name;
    int oneway = 0;                       // 1 along the way only, -1 against it only, 0 both
    double speed_fwd = 0, speed_bwd = 0;  // m/s
    int lanes_fwd = 1, lanes_bwd = 1;
};

struct Restriction {
    std::int64_t id, from_way, via_node, to_way;
    bool only;
};

class Collector : public osmium::handler::Handler {
  public:
    Collector(const std::string& path, Diagnostics& diag) : m_path(path), m_diag(diag) {}

    void node(const osmium::Node& n) {
        if (const char* h = n.tags()["highway"]; h && std::string_view(h) == "traffic_signals")
            signals.insert(n.id());
        progress();
    }

    void way(const osmium::Way& w) {
        progress();
        const osmium::TagList& t = w.tags();
        const char* highway = t["highway"];
        if (!highway) return;
        // A way given twice (merged extracts) would give every edge twice: the first is kept.
        if (!m_way_ids.insert(w.id()).second) {
            m_diag.warn("way " + std::to_string(w.id()) + " appears twice; the second is skipped");
            return;
        }
        // Junctions count every highway way, car or not (as netconvert does): a node where a
        // private driveway or a footway joins ends the edge there too.
        for (const auto& nr : w.nodes()) ++node_uses[nr.ref()];
        if (!is_car_highway(highway)) return;
        auto is = [&](const char* key, std::initializer_list<std::string_view> values) {
            const char* v = t[key];
            return v &&
                   std::find(values.begin(), values.end(), std::string_view(v)) != values.end();
        };
        if (is("area", {"yes"})) return;
        const bool car_yes = is("motor_vehicle", {"yes", "designated", "permissive"}) ||
                             is("motorcar", {"yes", "designated", "permissive"});
        if (is("motor_vehicle", {"no"}) || is("motorcar", {"no"})) return;
        if (is("access", {"no", "private"}) && !car_yes) return;

        OsmWay way;
        way.id = w.id();
        way.highway = highway;
        if (const char* name = t["name"]) {
            if (valid_utf8(name))
                way.name = name;
            else
                m_diag.warn("way " + std::to_string(w.id()) + ": name " + shown(name) +
                            " is not valid UTF-8, left out");
        }
        for (const auto& nr : w.nodes()) {
            if (!nr.location().valid()) {
                m_diag.warn("way " + std::to_string(w.id()) + ": node " + std::to_string(nr.ref()) +
                            " has no location, way skipped");
                return;
            }
            if (!way.nodes.empty() && way.nodes.back() == nr.ref()) continue;  // repeated node
            way.nodes.push_back(nr.ref());
            way.coords.push_back({nr.location().lon(), nr.location().lat()});
        }
        if (way.nodes.size() < 2) return;

        const std::string_view h = highway;
        if (is("oneway", {"yes", "true", "1"}))
            way.oneway = 1;
        else if (is("oneway", {"-1", "reverse"}))
            way.oneway = -1;
        else if (is("oneway", {"reversible", "alternating"})) {
            m_diag.warn("way " + std::to_string(w.id()) + ": oneway=" + t["oneway"] + ", skipped");
            return;
        } else if (!t["oneway"] && (is("junction", {"roundabout", "circular"}) || h == "motorway" ||
                                    h == "motorway_link"))
            way.oneway = 1;

        const ClassDefaults d = defaults_for(h);
        auto speed = [&](const char* key) -> std::optional<double> {
            const char* v = t[key];
            if (!v) return std::nullopt;
            const auto kmh = parse_maxspeed_kmh(v);
            if (!kmh && std::string_view(v) != "none")
                m_diag.warn("way " + std::to_string(w.id()) + ": " + key + "=" + shown(v) +
                            " not understood, using the " + std::string(h) + " default");
            return kmh ? std::optional<double>(*kmh / 3.6) : std::nullopt;
        };
        const double both = speed("maxspeed").value_or(d.speed);
        way.speed_fwd = speed("maxspeed:forward").value_or(both);
        way.speed_bwd = speed("maxspeed:backward").value_or(both);

        auto count = [&](const char* key) -> std::optional<int> {
            const char* v = t[key];
            if (!v) return std::nullopt;
            std::size_t used = 0;
            const auto n = number_prefix(v, &used);
            if (!n || *n < 1 || *n > kMostLanes) {
                m_diag.warn("way " + std::to_string(w.id()) + ": " + key + "=" + shown(v) +
                            " not understood, using the " + std::string(h) + " default");
                return std::nullopt;
            }
            return static_cast<int>(*n);
        };
        const auto lanes = count("lanes"), fwd = count("lanes:forward"),
                   bwd = count("lanes:backward");
        if (way.oneway != 0) {
            way.lanes_fwd = way.lanes_bwd = lanes.value_or(d.lanes);
        } else {
            way.lanes_fwd = fwd.value_or(lanes ? std::max(1, (*lanes + 1) / 2) : d.lanes);
            way.lanes_bwd = bwd.value_or(lanes ? std::max(1, *lanes - way.lanes_fwd) : d.lanes);
        }
        ways.push_back(std::move(way));
    }

    void relation(const osmium::Relation& r) {
        progress();
        const osmium::TagList& t = r.tags();
        const char* type = t["type"];
        if (!type || std::string_view(type) != "restriction") return;
        const char* kind = t["restriction:motorcar"] ? t["restriction:motorcar"] : t["restriction"];
        if (!kind) return;
        const std::string_view k = kind;
        const bool only = k.starts_with("only_");
        if (!only && !k.starts_with("no_")) return;
        Restriction res{r.id(), 0, 0, 0, only};
        bool via_way = false;
        for (const auto& m : r.members()) {
            const std::string_view role = m.role();
            if (role == "from" && m.type() == osmium::item_type::way)
                res.from_way = m.ref();
            else if (role == "to" && m.type() == osmium::item_type::way)
                res.to_way = m.ref();
            else if (role == "via" && m.type() == osmium::item_type::node)
                res.via_node = m.ref();
            else if (role == "via" && m.type() == osmium::item_type::way)
                via_way = true;
        }
        if (via_way) {
            m_diag.warn("restriction " + std::to_string(r.id()) +
                        ": via a way, not supported, skipped");
            return;
        }
        if (!res.from_way || !res.to_way || !res.via_node) {
            m_diag.warn("restriction " + std::to_string(r.id()) + ": incomplete members, skipped");
            return;
        }
        restrictions.push_back(res);
    }

    std::unordered_set<std::int64_t> signals;
    std::unordered_map<std::int64_t, int> node_uses;  // by highway ways of any kind
    std::vector<OsmWay> ways;
    std::vector<Restriction> restrictions;

  private:
    void progress() {
        if (++m_objects % 2000000 == 0)
            std::cerr << m_path << ": " << m_objects / 1000000 << "M objects read\n";
    }
    std::string m_path;
    Diagnostics& m_diag;
    std::size_t m_objects = 0;
    std::unordered_set<std::int64_t> m_way_ids;  // highway ways read so far
};

struct Segment {  // one directed edge before it goes into the builder
    std::int64_t way, from_node, to_node;
    std::size_t way_index;
    int segment;
    bool forward;
    std::vector<LonLat> coords;
    std::vector<std::int64_t> nodes;
};

}  // namespace

std::optional<double> parse_maxspeed_kmh(std::string_view v) {
    while (!v.empty() && v.front() == ' ') v.remove_prefix(1);
    if (v == "walk") return 5.0;
    if (const auto colon = v.find(':'); colon != std::string_view::npos) {
        // zone values: COUNTRY:urban|rural|motorway|trunk|living_street|zoneNN|zone:NN
        std::string_view zone = v.substr(colon + 1);
        const std::string_view country = v.substr(0, colon);
        if (zone.starts_with("zone")) {
            zone.remove_prefix(4);
            if (!zone.empty() && zone.front() == ':') zone.remove_prefix(1);
            std::size_t used = 0;
            if (auto n = number_prefix(zone, &used);
                n && used == zone.size() && *n > 0 && *n <= kFastestKmh)
                return *n;
            return std::nullopt;
        }
        if (zone == "urban") return 50.0;
        if (zone == "rural") return country == "DE" ? 100.0 : country == "FR" ? 80.0 : 90.0;
        if (zone == "motorway")
            return country == "DE" ? std::nullopt : std::optional<double>(120.0);
        if (zone == "trunk") return 100.0;
        if (zone == "living_street") return 20.0;
        return std::nullopt;
    }
    std::size_t used = 0;
    const auto n = number_prefix(v, &used);
    if (!n || *n <= 0 || *n > kFastestKmh) return std::nullopt;
    std::string_view unit = v.substr(used);
    while (!unit.empty() && unit.front() == ' ') unit.remove_prefix(1);
    if (unit.empty() || unit == "km/h" || unit == "kmh" || unit == "kph") return *n;
    if (unit == "mph") return *n * 1.609344;
    if (unit == "knots") return *n * 1.852;
    return std::nullopt;
}

namespace {

// libosmium's errors for bad values ("wrong format for coordinate: 'abc'", "illegal id:
// '99...'") quote the value but name no line. On such an error, and only then, the XML is
// scanned once more (expat) for the first element with an attribute of that value: its line.
// 0 when the message quotes nothing or no attribute holds it.
std::size_t line_of_quoted_value(const std::string& path, const std::string& message) {
    const auto close = message.rfind('\'');
    const auto open = close == std::string::npos ? close : message.rfind('\'', close - 1);
    if (open == std::string::npos) return 0;
    struct Scan {
        std::string value;
        XML_Parser parser;
        std::size_t line = 0;
    } scan{message.substr(open + 1, close - open - 1), XML_ParserCreate(nullptr), 0};
    XML_SetUserData(scan.parser, &scan);
    XML_SetStartElementHandler(scan.parser, [](void* data, const XML_Char*, const XML_Char** a) {
        auto& sc = *static_cast<Scan*>(data);
        for (std::size_t i = 0; a[i] && a[i + 1]; i += 2)
            if (sc.value == a[i + 1] && !sc.line) {
                sc.line = XML_GetCurrentLineNumber(sc.parser);
                XML_StopParser(sc.parser, XML_FALSE);
            }
    });
    try {
        const std::string text = read_maybe_gzipped(path);
        XML_Parse(scan.parser, text.data(),
                  static_cast<int>(std::min<std::size_t>(text.size(), INT_MAX)), XML_TRUE);
    } catch (const ParseError&) {
    }
    XML_ParserFree(scan.parser);
    return scan.line;
}

// libosmium 2.19 reads lat="41e101" as 0 (its coordinate parser scales the mantissa in a
// 64-bit integer that overflows), so a node would silently move to the equator. OSM writes
// coordinates in plain decimals: any other character in a lat or lon value is refused here.
void check_coordinates(const std::string& path, const std::string& text) {
    for (const char* key : {" lat=\"", " lon=\"", " lat='", " lon='"}) {
        const std::string_view k(key);
        for (auto at = text.find(k); at != std::string::npos; at = text.find(k, at + 1)) {
            const auto from = at + k.size();
            const auto to = text.find(k.back(), from);
            const std::string_view value(text.data() + from,
                                         (to == std::string::npos ? text.size() : to) - from);
            if (value.find_first_not_of("-+.0123456789") != std::string_view::npos)
                throw ParseError(path, line_at_offset(text, static_cast<std::ptrdiff_t>(at)),
                                 "coordinate " + shown(value) + " is not a plain decimal number");
        }
    }
}

// The car ways, their nodes' locations, signals and turn restrictions of an OSM file.
void collect(const std::string& path, Collector& collector) {
    try {
        using Index =
            osmium::index::map::FlexMem<osmium::unsigned_object_id_type, osmium::Location>;
        Index index;  // sparse for small extracts, dense for large ones
        osmium::handler::NodeLocationsForWays<Index> locations(index);
        locations.ignore_errors();  // a way's missing node is reported by the collector
        // XML (plain or gzipped) is read here, under read_maybe_gzipped's cap, not by
        // libosmium, which would inflate a bomb without bound, and its coordinates are
        // checked first. PBF blobs have libosmium's own cap; bz2 is left to libosmium.
        std::string text;
        const bool xml = path.ends_with(".osm") || path.ends_with(".osm.gz");
        if (xml) {
            text = read_maybe_gzipped(path);
            check_coordinates(path, text);
        }
        osmium::io::Reader reader(xml ? osmium::io::File(text.data(), text.size(), "osm")
                                      : osmium::io::File(path));
        osmium::apply(reader, locations, collector);
        reader.close();
    } catch (const ParseError&) {
        throw;
    } catch (const osmium::xml_error& e) {
        throw ParseError(path, e.line, std::string("malformed OSM XML: ") + e.error_string);
    } catch (const std::exception& e) {
        const std::string what = e.what();
        throw ParseError(path, path.ends_with(".pbf") ? 0 : line_of_quoted_value(path, what),
                         "cannot read OSM data: " + escaped(what, 300));
    }
}

// Local metric projection around the data's centre (equirectangular: fine at city scale).
struct Projection {
    double lon0 = 0, lat0 = 0, kx = 1, ky = 1;
    graph::XY operator()(LonLat p) const { return {(p.lon - lon0) * kx, (p.lat - lat0) * ky}; }
};

Projection centred_projection(const std::string& path, const Collector& collector) {
    Projection pr;
    double count = 0;
    for (const auto& w : collector.ways)
        for (const auto& c : w.coords) pr.lon0 += c.lon, pr.lat0 += c.lat, ++count;
    if (count == 0) throw ParseError(path, 0, "no roads a car may use");
    pr.lon0 /= count, pr.lat0 /= count;
    constexpr double kR = 6371008.8, kRad = std::numbers::pi / 180;
    pr.kx = kR * kRad * std::cos(pr.lat0 * kRad), pr.ky = kR * kRad;
    return pr;
}

// The edges: each way cut at its junctions, one edge per direction it may be driven.
struct Edges {
    std::vector<Segment> segments;  // segment i is edge i
    std::unordered_map<std::int64_t, std::vector<std::uint32_t>> of_way;
};

graph::EdgeSpec edge_spec(const OsmWay& w, const Segment& s, const Collector& collector,
                          const Projection& xy) {
    graph::EdgeSpec e;
    e.id = (s.forward ? "" : "-") + std::to_string(w.id) + "#" + std::to_string(s.segment);
    e.name = w.name;
    e.from_junction = std::to_string(s.from_node);
    e.to_junction = std::to_string(s.to_node);
    for (std::size_t j = 1; j < s.coords.size(); ++j)
        e.length_m += graph::haversine_m(s.coords[j - 1], s.coords[j]);
    e.length_m = std::max(e.length_m, 0.1);
    e.speed_mps = s.forward ? w.speed_fwd : w.speed_bwd;
    e.lanes = s.forward ? w.lanes_fwd : w.lanes_bwd;
    e.road_class = graph::road_class_from_type(w.highway);
    e.priority = defaults_for(w.highway).priority;
    e.traffic_light = collector.signals.count(s.to_node) > 0;
    e.shape_lonlat = s.coords;
    for (const auto& c : s.coords) e.shape_xy.push_back(xy(c));
    return e;
}

Edges add_edges(const Collector& collector, const Projection& xy,
                graph::RoadGraphBuilder& builder) {
    // Junctions: nodes used more than once by highway ways (car or not), way ends, and
    // traffic signals (as netconvert does: an edge then ends exactly at its light).
    auto junction = [&](const OsmWay& w, std::size_t i) {
        if (i == 0 || i + 1 == w.nodes.size() || collector.signals.count(w.nodes[i]) > 0)
            return true;
        const auto uses = collector.node_uses.find(w.nodes[i]);
        return uses != collector.node_uses.end() && uses->second > 1;
    };
    Edges edges;
    for (std::size_t wi = 0; wi < collector.ways.size(); ++wi) {
        const OsmWay& w = collector.ways[wi];
        std::size_t begin = 0;
        int k = 0;
        for (std::size_t i = 1; i < w.nodes.size(); ++i) {
            if (!junction(w, i)) continue;
            for (bool forward : {true, false}) {
                if ((forward && w.oneway == -1) || (!forward && w.oneway == 1)) continue;
                Segment s{w.id, 0, 0, wi, k, forward, {}, {}};
                s.coords.assign(w.coords.begin() + static_cast<std::ptrdiff_t>(begin),
                                w.coords.begin() + static_cast<std::ptrdiff_t>(i) + 1);
                s.nodes.assign(w.nodes.begin() + static_cast<std::ptrdiff_t>(begin),
                               w.nodes.begin() + static_cast<std::ptrdiff_t>(i) + 1);
                if (!forward) {
                    std::reverse(s.coords.begin(), s.coords.end());
                    std::reverse(s.nodes.begin(), s.nodes.end());
                }
                s.from_node = s.nodes.front();
                s.to_node = s.nodes.back();
                builder.add_edge(edge_spec(w, s, collector, xy));
                edges.of_way[w.id].push_back(static_cast<std::uint32_t>(edges.segments.size()));
                edges.segments.push_back(std::move(s));
            }
            begin = i;
            ++k;
        }
    }
    return edges;
}

bool reverses(const Segment& in, const Segment& out) {
    return out.way == in.way && out.segment == in.segment && out.forward != in.forward;
}

// Movements at every junction (U-turns only at dead ends unless allowed), less those the
// turn restrictions forbid.
std::set<std::pair<std::uint32_t, std::uint32_t>> movements(const Collector& collector,
                                                            const Edges& edges,
                                                            const OsmOptions& options,
                                                            Diagnostics& diag) {
    const auto& segments = edges.segments;
    std::unordered_map<std::int64_t, std::vector<std::uint32_t>> starting_at;
    for (std::uint32_t s = 0; s < segments.size(); ++s)
        starting_at[segments[s].from_node].push_back(s);
    std::set<std::pair<std::uint32_t, std::uint32_t>> moves;
    for (std::uint32_t s = 0; s < segments.size(); ++s) {
        const auto& outs = starting_at[segments[s].to_node];
        for (auto a : outs) {
            if (reverses(segments[s], segments[a]) && !options.allow_uturns && outs.size() > 1)
                continue;  // not a dead end
            moves.emplace(s, a);
        }
    }
    for (const auto& r : collector.restrictions) {
        const auto from = edges.of_way.find(r.from_way), to = edges.of_way.find(r.to_way);
        if (from == edges.of_way.end() || to == edges.of_way.end()) {
            diag.warn("restriction " + std::to_string(r.id) +
                      ": its ways are not car roads here, skipped");
            continue;
        }
        std::size_t applied = 0;
        for (auto s : from->second) {
            if (segments[s].to_node != r.via_node) continue;
            for (auto a : starting_at[r.via_node]) {
                const bool to_way = segments[a].way == r.to_way;
                if (r.only ? !to_way : to_way) applied += moves.erase({s, a});
            }
        }
        if (!applied)
            diag.warn("restriction " + std::to_string(r.id) + ": no movement at node " +
                      std::to_string(r.via_node) + " matched");
    }
    return moves;
}

}  // namespace

graph::RoadGraph read_osm(const std::string& path, const OsmOptions& options, Diagnostics& diag) {
    const auto start = std::chrono::steady_clock::now();
    Collector collector(path, diag);
    collect(path, collector);
    const Projection xy = centred_projection(path, collector);
    graph::RoadGraphBuilder builder;
    const Edges edges = add_edges(collector, xy, builder);
    for (const auto& [s, a] : movements(collector, edges, options, diag)) {
        const auto& in = edges.segments[s];
        const auto& out = edges.segments[a];
        const std::vector<graph::XY> p = {xy(in.coords[in.coords.size() - 2]),
                                          xy(in.coords.back())};
        const std::vector<graph::XY> q = {xy(out.coords[0]), xy(out.coords[1])};
        const double angle = graph::turn_angle_deg(p, q);
        builder.add_transition(
            graph::EdgeIndex(s), graph::EdgeIndex(a),
            reverses(in, out) ? graph::TurnClass::uturn : graph::turn_class_from_angle(angle),
            angle);
    }
    if (collector.ways.size() > 100000)  // large files: say what took the time
        std::cerr << path << ": " << collector.ways.size() << " car ways, "
                  << collector.restrictions.size() << " turn restrictions, read in "
                  << std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()
                  << " s\n";
    return std::move(builder).build();
}

}  // namespace routepref::importers
