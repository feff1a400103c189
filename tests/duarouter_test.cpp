// Oracle: SUMO's duarouter, given the same per-edge costs through a weights file (custom
// attribute, -x, --weights.minor-penalty 0), must choose the same routes as our Dijkstra.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <pugixml.hpp>
#include <random>
#include <sstream>

#include "graph/shortest_path.hpp"
#include "importers/sumo_net.hpp"

namespace routepref {
namespace {

using graph::EdgeIndex;

TEST(Duarouter, ShortestTimeRoutesEqualDuarouter) {
    const std::string net = "/usr/share/sumo/tools/game/DRT/osm.net.xml";
    ASSERT_TRUE(std::filesystem::exists(net)) << "run scripts/setup.sh";
    importers::Diagnostics diag;
    const auto g = importers::read_sumo_net(net, {}, diag);
    const auto comp = graph::strong_components(g);

    const auto dir = std::filesystem::temp_directory_path() / "routepref_duarouter_test";
    std::filesystem::create_directories(dir);
    Eigen::VectorXd cost(g.num_edges());
    {
        std::ofstream w(dir / "weights.xml");
        w << "<meandata>\n  <interval id=\"w\" begin=\"0\" end=\"1000000\">\n";
        char buf[64];
        for (std::size_t e = 0; e < g.num_edges(); ++e) {
            cost[e] = g.travel_time_s(EdgeIndex(e));
            std::snprintf(buf, sizeof buf, "%.17g", cost[e]);
            w << "    <edge id=\"" << g.edge_id(EdgeIndex(e)) << "\" rpcost=\"" << buf << "\"/>\n";
        }
        w << "  </interval>\n</meandata>\n";
    }
    std::vector<std::uint32_t> big;
    for (std::uint32_t e = 0; e < g.num_edges(); ++e)
        if (comp.component[e] == 0) big.push_back(e);
    std::mt19937 rng(2026);
    std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
    while (pairs.size() < 50) {
        const auto a = big[rng() % big.size()], b = big[rng() % big.size()];
        if (a != b) pairs.emplace_back(a, b);
    }
    {
        std::ofstream t(dir / "trips.xml");
        t << "<routes>\n";
        for (std::size_t i = 0; i < pairs.size(); ++i)
            t << "  <trip id=\"" << i << "\" depart=\"" << i << "\" from=\""
              << g.edge_id(EdgeIndex(pairs[i].first)) << "\" to=\""
              << g.edge_id(EdgeIndex(pairs[i].second)) << "\"/>\n";
        t << "</routes>\n";
    }
    const std::string cmd = "cd " + dir.string() + " && SUMO_HOME=/usr/share/sumo duarouter -n " +
                            net +
                            " --route-files trips.xml -w weights.xml -x rpcost"
                            " --weights.minor-penalty 0 -o routes.rou.xml --no-step-log"
                            " --no-warnings > duarouter.log 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << "duarouter failed, see " << dir / "duarouter.log";

    pugi::xml_document doc;
    ASSERT_TRUE(doc.load_file((dir / "routes.rou.xml").c_str()));
    const Eigen::VectorXd no_turn_cost = Eigen::VectorXd::Zero(g.num_transitions());
    int compared = 0, identical = 0;
    for (pugi::xml_node v : doc.child("routes").children("vehicle")) {
        const auto i = std::stoul(v.attribute("id").value());
        std::vector<std::string> theirs;
        std::istringstream words(v.child("route").attribute("edges").value());
        for (std::string s; words >> s;) theirs.push_back(s);
        const auto ours = graph::shortest_path(g, cost, no_turn_cost, EdgeIndex(pairs[i].first),
                                               EdgeIndex(pairs[i].second));
        ASSERT_TRUE(ours);
        std::vector<std::string> mine;
        for (auto e : ours->edges) mine.push_back(g.edge_id(e));
        ++compared;
        identical += mine == theirs;
        EXPECT_EQ(mine, theirs) << "pair " << i;
    }
    EXPECT_EQ(compared, 50);
    EXPECT_EQ(identical, 50);
}

}  // namespace
}  // namespace routepref
