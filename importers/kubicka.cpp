#include "importers/kubicka.hpp"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>

namespace routepref::importers {

namespace {

// Whitespace-separated numbers of each line; a line with a different count fails.
template <class F>
void read_rows(const std::string& path, std::size_t columns, F&& row) {
    std::ifstream in(path);
    if (!in) throw ParseError(path, 0, "cannot open file");
    std::string line;
    std::vector<double> v(columns);
    for (std::size_t n = 1; std::getline(in, line); ++n) {
        if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
        const char* p = line.data();
        const char* end = line.data() + line.size();
        for (std::size_t c = 0; c < columns; ++c) {
            while (p < end && (*p == ' ' || *p == '\t')) ++p;
            auto [q, ec] = std::from_chars(p, end, v[c]);
            if (ec != std::errc() || !std::isfinite(v[c]))
                throw ParseError(
                    path, n,
                    "expected " + std::to_string(columns) + " numbers, got " + shown(line));
            p = q;
        }
        row(v, n);
    }
}

}  // namespace

KubickaTrack read_kubicka(const std::string& folder) {
    const std::filesystem::path dir(folder);
    const std::string name =
        dir.filename().empty() ? dir.parent_path().filename().string() : dir.filename().string();
    const std::string base = (dir / name).string();
    KubickaTrack track;
    track.name = name;

    std::vector<graph::LonLat> nodes;
    read_rows(base + ".nodes", 2, [&](const std::vector<double>& v, std::size_t n) {
        if (std::abs(v[0]) > 180 || std::abs(v[1]) > 90)
            throw ParseError(base + ".nodes", n, "not a longitude and latitude");
        nodes.push_back({v[0], v[1]});
    });
    if (nodes.empty()) throw ParseError(base + ".nodes", 0, "no nodes");
    // local metric projection around the first node
    const double lon0 = nodes[0].lon, lat0 = nodes[0].lat;
    const double kx = 111319.49 * std::cos(lat0 * 3.14159265358979323846 / 180), ky = 110574.27;
    graph::RoadGraphBuilder builder;
    std::vector<std::pair<std::uint32_t, std::uint32_t>> arcs;
    read_rows(base + ".arcs", 2, [&](const std::vector<double>& v, std::size_t n) {
        const auto count = static_cast<double>(nodes.size());
        if (!(v[0] >= 0 && v[0] < count && v[1] >= 0 && v[1] < count))  // before any cast
            throw ParseError(base + ".arcs", n, "node number out of range");
        const auto a = static_cast<std::size_t>(v[0]), b = static_cast<std::size_t>(v[1]);
        graph::EdgeSpec e;
        e.id = std::to_string(arcs.size());
        e.from_junction = std::to_string(a);
        e.to_junction = std::to_string(b);
        e.shape_lonlat = {nodes[a], nodes[b]};
        for (const auto& p : e.shape_lonlat)
            e.shape_xy.push_back({(p.lon - lon0) * kx, (p.lat - lat0) * ky});
        e.length_m = std::max(0.1, graph::haversine_m(nodes[a], nodes[b]));
        e.speed_mps = 13.89;
        builder.add_edge(std::move(e));
        arcs.emplace_back(static_cast<std::uint32_t>(a), static_cast<std::uint32_t>(b));
    });
    std::vector<std::vector<std::uint32_t>> starting(nodes.size());
    for (std::uint32_t j = 0; j < arcs.size(); ++j) starting[arcs[j].first].push_back(j);
    auto xy = [&](std::uint32_t n) {
        return graph::XY{(nodes[n].lon - lon0) * kx, (nodes[n].lat - lat0) * ky};
    };
    for (std::uint32_t j = 0; j < arcs.size(); ++j)
        for (auto k : starting[arcs[j].second]) {
            const std::vector<graph::XY> in = {xy(arcs[j].first), xy(arcs[j].second)};
            const std::vector<graph::XY> out = {xy(arcs[k].first), xy(arcs[k].second)};
            const double angle = graph::turn_angle_deg(in, out);
            const bool uturn = arcs[k].second == arcs[j].first;
            builder.add_transition(
                graph::EdgeIndex(j), graph::EdgeIndex(k),
                uturn ? graph::TurnClass::uturn : graph::turn_class_from_angle(angle), angle);
        }
    track.graph = std::move(builder).build();
    read_rows(base + ".track", 3, [&](const std::vector<double>& v, std::size_t n) {
        if (std::abs(v[0]) > 180 || std::abs(v[1]) > 90 || std::abs(v[2]) > 1e10)
            throw ParseError(base + ".track", n, "not a longitude, latitude and time");
        track.points.push_back({v[0], v[1], v[2]});
    });
    read_rows(base + ".route", 1, [&](const std::vector<double>& v, std::size_t n) {
        if (v[0] < 0 || v[0] >= static_cast<double>(arcs.size()))
            throw ParseError(base + ".route", n, "arc number out of range");
        track.route.push_back(graph::EdgeIndex(static_cast<std::uint32_t>(v[0])));
    });
    return track;
}

}  // namespace routepref::importers
