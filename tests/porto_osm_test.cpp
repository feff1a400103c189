// The OSM importer on real data: Porto's drivable roads (../shared/data/porto, skipped when
// absent). Oracle: SUMO's netconvert of the same extract and duarouter on that network.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <pugixml.hpp>
#include <random>

#include "graph/shortest_path.hpp"
#include "importers/network.hpp"
#include "tests/shared_data.hpp"

namespace routepref::importers {
namespace {

using graph::EdgeIndex;

const std::string kPorto = std::string(ROUTEPREF_SHARED_DIR) + "/data/porto";

// The edge of g nearest to the middle of edge e of h among those heading the same way (within
// 45 degrees): both directions of a two-way street lie on the same line.
std::optional<EdgeIndex> same_way(const graph::RoadGraph& g, const graph::RoadGraph& h,
                                  EdgeIndex e) {
    const auto s = h.shape_lonlat(e);
    const auto p0 = s[(s.size() - 1) / 2], p1 = s[(s.size() - 1) / 2 + 1];
    const double kx = 111320 * std::cos(p0.lat * std::numbers::pi / 180), ky = 110540;
    const double hx = (p1.lon - p0.lon) * kx, hy = (p1.lat - p0.lat) * ky, hn = std::hypot(hx, hy);
    const graph::LonLat p{(p0.lon + p1.lon) / 2, (p0.lat + p1.lat) / 2};
    std::optional<EdgeIndex> best;
    double best_d = 15;  // metres
    for (std::uint32_t f = 0; f < g.num_edges(); ++f) {
        const auto t = g.shape_lonlat(EdgeIndex(f));
        for (std::size_t i = 0; i + 1 < t.size(); ++i) {
            const double ax = (t[i].lon - p.lon) * kx, ay = (t[i].lat - p.lat) * ky;
            const double dx = (t[i + 1].lon - t[i].lon) * kx, dy = (t[i + 1].lat - t[i].lat) * ky;
            const double l2 = dx * dx + dy * dy;
            if (l2 <= 0 ||
                (dx * hx + dy * hy) / (std::sqrt(l2) * hn) < std::cos(std::numbers::pi / 4))
                continue;
            const double u = std::clamp(-(ax * dx + ay * dy) / l2, 0.0, 1.0);
            const double d = std::hypot(ax + u * dx, ay + u * dy);
            if (d < best_d) best_d = d, best = EdgeIndex(f);
        }
    }
    return best;
}

TEST(PortoOsm, ShortestTimesMatchDuarouterOnNetconvertsNetwork) {
    ROUTEPREF_REQUIRE_SHARED(kPorto + "/porto_drive.osm.pbf");
    const auto dir = std::filesystem::temp_directory_path() / "routepref_porto";
    std::filesystem::create_directories(dir);
    const auto net = (dir / "porto.net.xml").string();
    if (!std::filesystem::exists(net)) {
        const std::string cmd = "SUMO_HOME=/usr/share/sumo netconvert --osm-files " + kPorto +
                                "/porto_drive.osm.gz -o " + net + " > " +
                                (dir / "netconvert.log").string() + " 2>&1";
        ASSERT_EQ(std::system(cmd.c_str()), 0) << "netconvert failed";
    }
    Diagnostics d1, d2;
    const auto osm = load_network(kPorto + "/porto_drive.osm.pbf", {}, d1);
    const auto sumo = load_network(net, {}, d2);
    const auto c1 = graph::strong_components(osm), c2 = graph::strong_components(sumo);
    Eigen::VectorXd time(osm.num_edges());
    for (std::uint32_t e = 0; e < osm.num_edges(); ++e) time[e] = osm.travel_time_s(EdgeIndex(e));
    const Eigen::VectorXd no_turns = Eigen::VectorXd::Zero(osm.num_transitions());

    // 100 random pairs of non-service edges (netconvert keeps no service roads for cars)
    std::vector<std::uint32_t> pool;
    for (std::uint32_t e = 0; e < osm.num_edges(); ++e)
        if (c1.component[e] == 0 && osm.road_class(EdgeIndex(e)) != graph::RoadClass::service)
            pool.push_back(e);
    std::mt19937 rng(5);
    std::vector<double> ours;
    std::ofstream trips(dir / "trips.xml");
    trips << "<routes>\n";
    while (ours.size() < 100) {
        const EdgeIndex a(pool[rng() % pool.size()]), b(pool[rng() % pool.size()]);
        const auto sa = same_way(sumo, osm, a), sb = same_way(sumo, osm, b);
        if (!sa || !sb || *sa == *sb || c2.component[sa->value()] != 0 ||
            c2.component[sb->value()] != 0)
            continue;
        const auto p = graph::shortest_path(osm, time, no_turns, a, b);
        ASSERT_TRUE(p);
        trips << "<trip id=\"" << ours.size() << "\" depart=\"0\" from=\"" << sumo.edge_id(*sa)
              << "\" to=\"" << sumo.edge_id(*sb) << "\"/>\n";
        ours.push_back(p->cost + time[a.value()]);  // duarouter counts the first edge too
    }
    trips << "</routes>\n";
    trips.close();
    const std::string cmd = "cd " + dir.string() + " && SUMO_HOME=/usr/share/sumo duarouter -n " +
                            net +
                            " --route-files trips.xml --weights.minor-penalty 0 -o routes.rou.xml"
                            " --no-step-log --no-warnings > duarouter.log 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << "duarouter failed";
    pugi::xml_document doc;
    ASSERT_TRUE(doc.load_file((dir / "routes.rou.alt.xml").c_str()));
    int compared = 0, within = 0;
    for (pugi::xml_node v : doc.child("routes").children("vehicle")) {
        const double theirs =
            v.child("routeDistribution").child("route").attribute("cost").as_double();
        const double mine = ours[std::stoul(v.attribute("id").value())];
        ++compared;
        within += std::abs(mine / theirs - 1) <= 0.10;
    }
    std::cerr << within << " of " << compared << " travel times within 10 % of duarouter's\n";
    EXPECT_EQ(compared, 100);
    EXPECT_GE(within, 90);
}

}  // namespace
}  // namespace routepref::importers
