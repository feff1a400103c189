#include "importers/graph_file.hpp"

#include <zlib.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <string_view>

#include "importers/diagnostics.hpp"
#include "importers/sumo_net.hpp"

namespace routepref::importers {

static_assert(std::endian::native == std::endian::little,
              "the .rpgraph format is little-endian, as is the host it is written on");

namespace {

constexpr std::string_view kMagic = "RPGRAPH\n";
constexpr std::uint32_t kVersion = 1;

std::uint32_t crc32_of(std::string_view bytes) {
    // zlib's crc32 takes at most UINT_MAX bytes at a time
    uLong crc = crc32(0L, Z_NULL, 0);
    for (std::size_t at = 0; at < bytes.size();) {
        const auto n = static_cast<uInt>(
            std::min<std::size_t>(bytes.size() - at, std::numeric_limits<uInt>::max()));
        crc = crc32(crc, reinterpret_cast<const Bytef*>(bytes.data() + at), n);
        at += n;
    }
    return static_cast<std::uint32_t>(crc);
}

class Writer {
  public:
    template <typename T>
    void put(T v) {
        static_assert(std::is_trivially_copyable_v<T>);
        m_out.append(reinterpret_cast<const char*>(&v), sizeof v);
    }
    void put(std::string_view s) {
        if (s.size() > std::numeric_limits<std::uint32_t>::max())
            throw std::runtime_error("a string of the graph is too long to save");
        put(static_cast<std::uint32_t>(s.size()));
        m_out.append(s);
    }
    std::string& bytes() { return m_out; }

  private:
    std::string m_out;
};

// A cursor over the file's bytes: every read checks that the bytes are there.
class Cursor {
  public:
    Cursor(const std::string& path, std::string_view bytes) : m_path(path), m_bytes(bytes) {}
    template <typename T>
    T get(const char* what) {
        static_assert(std::is_trivially_copyable_v<T>);
        need(sizeof(T), what);
        T v;
        std::memcpy(&v, m_bytes.data() + m_at, sizeof v);
        m_at += sizeof v;
        return v;
    }
    std::string text(const char* what) {
        const auto n = get<std::uint32_t>(what);
        need(n, what);
        std::string s(m_bytes.substr(m_at, n));
        m_at += n;
        return s;
    }
    // n items of `bytes_each` must still fit (a count that cannot be true is refused before
    // anything of that size is allocated)
    void expect(std::uint64_t n, std::size_t bytes_each, const char* what) const {
        if (n > (m_bytes.size() - m_at) / bytes_each)
            fail(std::string(what) + ": more than the file holds");
    }
    [[noreturn]] void fail(const std::string& what) const {
        throw ParseError(m_path, 0, "at byte " + std::to_string(m_at) + ": " + what);
    }
    std::size_t at() const { return m_at; }

  private:
    void need(std::size_t n, const char* what) const {
        if (n > m_bytes.size() - m_at) fail(std::string("truncated in ") + what);
    }
    const std::string& m_path;
    std::string_view m_bytes;
    std::size_t m_at = 0;
};

}  // namespace

void write_graph_file(const graph::RoadGraph& g, const std::string& vclass,
                      const std::string& path) {
    using graph::EdgeIndex;
    using graph::TransitionIndex;
    Writer w;
    w.bytes().append(kMagic);
    w.put(kVersion);
    w.put(std::string_view(vclass));
    w.put(static_cast<std::uint8_t>(g.geo_referenced()));
    w.put(static_cast<std::uint64_t>(g.num_edges()));
    w.put(static_cast<std::uint64_t>(g.num_transitions()));
    for (std::size_t i = 0; i < g.num_edges(); ++i) {
        const EdgeIndex e(static_cast<std::uint32_t>(i));
        w.put(std::string_view(g.edge_id(e)));
        w.put(std::string_view(g.name(e)));
        w.put(std::string_view(g.junction_id(g.from_junction(e))));
        w.put(std::string_view(g.junction_id(g.to_junction(e))));
        w.put(g.length_m(e));
        w.put(g.speed_mps(e));
        w.put(static_cast<std::int32_t>(g.lanes(e)));
        w.put(static_cast<std::int32_t>(g.priority(e)));
        w.put(static_cast<std::uint8_t>(g.road_class(e)));
        w.put(static_cast<std::uint8_t>(g.traffic_light(e)));
        const auto xy = g.shape_xy(e);
        w.put(static_cast<std::uint32_t>(xy.size()));
        for (const auto p : xy) w.put(p.x), w.put(p.y);
        if (g.geo_referenced())
            for (const auto p : g.shape_lonlat(e)) w.put(p.lon), w.put(p.lat);
    }
    for (std::size_t i = 0; i < g.num_transitions(); ++i) {
        const TransitionIndex t(static_cast<std::uint32_t>(i));
        w.put(g.transition_source(t).value());
        w.put(g.transition_target(t).value());
        w.put(static_cast<std::uint8_t>(g.turn(t)));
        w.put(g.turn_angle_deg(t));
    }
    w.put(crc32_of(w.bytes()));

    // written whole, then renamed over the file: a crash leaves the old file or the new one
    const std::string tmp = path + ".tmp";
    {
        std::ofstream out(tmp, std::ios::binary);
        if (!out) throw std::runtime_error(path + ": cannot write " + tmp);
        out.write(w.bytes().data(), static_cast<std::streamsize>(w.bytes().size()));
        out.close();
        if (!out) {
            std::filesystem::remove(tmp);
            throw std::runtime_error(path + ": cannot write " + tmp);
        }
    }
    std::filesystem::rename(tmp, path);
}

graph::RoadGraph read_graph_file(const std::string& path, const std::string& vclass) {
    const std::string data = read_maybe_gzipped(path);  // one read into a buffer of its size
    const std::string_view all(data);
    if (!all.starts_with(kMagic))
        throw ParseError(path, 0, "not a routepref graph file (.rpgraph)");
    if (all.size() < kMagic.size() + sizeof(std::uint32_t) * 2)
        throw ParseError(path, 0, "truncated: no version or CRC-32");
    {
        std::uint32_t saved;
        std::memcpy(&saved, data.data() + data.size() - sizeof saved, sizeof saved);
        if (saved != crc32_of(all.substr(0, all.size() - sizeof saved)))
            throw ParseError(path, 0, "damaged or truncated: its CRC-32 does not match");
    }
    Cursor in(path, all.substr(0, all.size() - sizeof(std::uint32_t)));
    in.get<std::array<char, kMagic.size()>>("the magic");
    if (const auto version = in.get<std::uint32_t>("the version"); version != kVersion)
        in.fail("format version " + std::to_string(version) + ", this routepref reads version " +
                std::to_string(kVersion));
    if (const auto saved_for = in.text("the vehicle class"); saved_for != vclass)
        in.fail("saved for vehicle class '" + saved_for + "', asked for '" + vclass +
                "': save it again from its source with --vclass " + vclass);
    const bool geo = in.get<std::uint8_t>("the geo-reference flag") != 0;
    const auto edges = in.get<std::uint64_t>("the edge count");
    const auto transitions = in.get<std::uint64_t>("the transition count");
    constexpr std::size_t kSmallestEdge = 4 * 4 + 8 * 2 + 4 * 2 + 2 + 4;
    constexpr std::size_t kTransition = 4 + 4 + 1 + 8;
    in.expect(edges, kSmallestEdge, "the edge count");
    if (edges >= graph::EdgeIndex::kInvalid) in.fail("more edges than an edge index can number");
    graph::RoadGraphBuilder builder;
    for (std::uint64_t i = 0; i < edges; ++i) {
        graph::EdgeSpec spec;
        spec.id = in.text("an edge id");
        spec.name = in.text("an edge name");
        spec.from_junction = in.text("a junction id");
        spec.to_junction = in.text("a junction id");
        spec.length_m = in.get<double>("an edge length");
        spec.speed_mps = in.get<double>("an edge speed");
        spec.lanes = in.get<std::int32_t>("an edge's lanes");
        spec.priority = in.get<std::int32_t>("an edge's priority");
        const auto cls = in.get<std::uint8_t>("a road class");
        if (cls >= graph::kRoadClassCount) in.fail("road class " + std::to_string(cls));
        spec.road_class = static_cast<graph::RoadClass>(cls);
        spec.traffic_light = in.get<std::uint8_t>("a traffic-light flag") != 0;
        const auto points = in.get<std::uint32_t>("a shape's point count");
        in.expect(points, geo ? 32 : 16, "a shape's point count");
        spec.shape_xy.resize(points);
        for (auto& p : spec.shape_xy)
            p.x = in.get<double>("a shape"), p.y = in.get<double>("a shape");
        if (geo) {
            spec.shape_lonlat.resize(points);
            for (auto& p : spec.shape_lonlat)
                p.lon = in.get<double>("a shape"), p.lat = in.get<double>("a shape");
        }
        try {
            builder.add_edge(std::move(spec));
        } catch (const std::invalid_argument& e) {  // a duplicate id
            in.fail(e.what());
        }
    }
    in.expect(transitions, kTransition, "the transition count");
    for (std::uint64_t i = 0; i < transitions; ++i) {
        const auto from = in.get<std::uint32_t>("a transition");
        const auto to = in.get<std::uint32_t>("a transition");
        const auto turn = in.get<std::uint8_t>("a transition's turn");
        const auto angle = in.get<double>("a transition's angle");
        if (from >= edges || to >= edges) in.fail("a transition names an edge the file has not");
        if (turn >= graph::kTurnClassCount) in.fail("turn class " + std::to_string(turn));
        builder.add_transition(graph::EdgeIndex(from), graph::EdgeIndex(to),
                               static_cast<graph::TurnClass>(turn), angle);
    }
    if (in.at() != all.size() - sizeof(std::uint32_t)) in.fail("bytes after the last transition");
    auto g = std::move(builder).build();
    if (g.geo_referenced() != geo && edges > 0)
        in.fail("the geo-reference flag and the shapes differ");
    return g;
}

}  // namespace routepref::importers
