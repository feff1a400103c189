// Map matching of traces simulated by SUMO on the DRT network: vehicles drive given routes,
// SUMO writes 1 Hz geo FCD and its own record of the driven routes (--vehroute-output with
// exit times, the oracle); the test adds 5 m Gaussian noise and samples every 1 s and 15 s.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <pugixml.hpp>
#include <random>
#include <sstream>
#include <unordered_set>

#include "graph/shortest_path.hpp"
#include "importers/sumo_net.hpp"
#include "importers/trace_readers.hpp"
#include "matching/map_matcher.hpp"

namespace routepref::matching {
using namespace routepref::importers;
namespace {

using graph::EdgeIndex;

TEST(SumoTraces, MatchedEdgesAgreeWithSumosRoutes) {
    const std::string net = "/usr/share/sumo/tools/game/DRT/osm.net.xml";
    ASSERT_TRUE(std::filesystem::exists(net)) << "run scripts/setup.sh";
    Diagnostics diag;
    const auto g = read_sumo_net(net, {}, diag);
    const auto comp = graph::strong_components(g);
    Eigen::VectorXd time(g.num_edges());
    for (std::uint32_t e = 0; e < g.num_edges(); ++e) time[e] = g.travel_time_s(EdgeIndex(e));
    const Eigen::VectorXd no_turns = Eigen::VectorXd::Zero(g.num_transitions());

    const auto dir = std::filesystem::temp_directory_path() / "routepref_sumo_traces";
    std::filesystem::create_directories(dir);
    {
        std::mt19937 rng(8);
        std::ofstream r(dir / "routes.rou.xml");
        r << "<routes>\n";
        for (int v = 0, made = 0; made < 30; ++v) {
            const EdgeIndex a(rng() % g.num_edges()), b(rng() % g.num_edges());
            if (comp.component[a.value()] || comp.component[b.value()] || a == b) continue;
            const auto p = graph::shortest_path(g, time, no_turns, a, b);
            if (!p || p->edges.size() < 8) continue;
            r << "  <vehicle id=\"v" << made << "\" depart=\"" << made * 5 << "\"><route edges=\"";
            for (std::size_t i = 0; i < p->edges.size(); ++i)
                r << (i ? " " : "") << g.edge_id(p->edges[i]);
            r << "\"/></vehicle>\n";
            ++made;
        }
        r << "</routes>\n";
    }
    const std::string cmd =
        "cd " + dir.string() + " && SUMO_HOME=/usr/share/sumo sumo -n " + net +
        " -r routes.rou.xml --fcd-output fcd.xml --fcd-output.geo true --device.fcd.period 1"
        " --vehroute-output vehroutes.xml --vehroute-output.exit-times --end 5000"
        " --seed 42 --no-step-log --no-warnings > sumo.log 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << "sumo failed, see " << dir / "sumo.log";

    // the oracle: the routes SUMO says the vehicles drove
    pugi::xml_document vr;
    ASSERT_TRUE(vr.load_file((dir / "vehroutes.xml").c_str()));
    struct Driven {
        std::vector<EdgeIndex> edges;
        std::vector<double> exit;  // time the vehicle left each edge
        double depart = 0;
    };
    std::map<std::string, Driven> truth;
    for (pugi::xml_node v : vr.child("routes").children("vehicle")) {
        Driven& d = truth[v.attribute("id").value()];
        d.depart = v.attribute("depart").as_double();
        std::istringstream words(v.child("route").attribute("edges").value());
        for (std::string id; words >> id;) d.edges.push_back(*g.find_edge(id));
        std::istringstream times(v.child("route").attribute("exitTimes").value());
        for (double t; times >> t;) d.exit.push_back(t);
        ASSERT_EQ(d.exit.size(), d.edges.size()) << "vehroute without exit times";
    }
    const auto fcd = read_fcd((dir / "fcd.xml").string());
    ASSERT_GE(fcd.size(), 25u);

    for (const int period : {1, 15}) {
        const MapMatcher matcher(g);  // default parameters
        std::mt19937 rng(period);
        std::normal_distribution<double> noise(0, 5.0);  // metres
        std::size_t edges = 0, hits = 0;
        double len_all = 0, len_hit = 0, got_all = 0, got_true = 0;
        for (const auto& [id, points, line, resumed] : fcd) {
            if (!truth.count(id)) continue;
            std::vector<graph::GpsPoint> trace;  // no times: no outlier check
            double first_t = 0, last_t = 0;
            for (std::size_t i = 0; i < points.size(); i += static_cast<std::size_t>(period)) {
                if (trace.empty()) first_t = points[i].t;
                last_t = points[i].t;
                const double kx = 111319.49 * std::cos(points[i].lat * M_PI / 180), ky = 110574.27;
                trace.push_back({points[i].lon + noise(rng) / kx, points[i].lat + noise(rng) / ky});
            }
            std::unordered_set<std::uint32_t> got;
            for (const auto& span : matcher.match(trace).spans)
                for (auto e : span.edges) got.insert(e.value());
            // score the edges driven while the trace observed the vehicle (exit times say when)
            const Driven& d = truth[id];
            for (std::size_t k = 0; k < d.edges.size(); ++k) {
                const double entered = k ? d.exit[k - 1] : d.depart;
                if (d.exit[k] < first_t || entered > last_t) continue;
                const auto e = d.edges[k];
                edges += 1, hits += got.count(e.value());
                len_all += g.length_m(e);
                if (got.count(e.value())) len_hit += g.length_m(e);
            }
            // precision: the matched length on edges the vehicle drove
            for (auto e : got) {
                got_all += g.length_m(graph::EdgeIndex(e));
                if (std::find(d.edges.begin(), d.edges.end(), graph::EdgeIndex(e)) != d.edges.end())
                    got_true += g.length_m(graph::EdgeIndex(e));
            }
        }
        const double accuracy = static_cast<double>(hits) / static_cast<double>(edges);
        std::cerr << "sampling every " << period << " s: " << accuracy << " of " << edges
                  << " edges matched (" << len_hit / len_all << " by length), precision "
                  << got_true / got_all << " by length\n";
        EXPECT_GE(accuracy, period == 1 ? 0.98 : 0.95);
        EXPECT_GE(got_true / got_all, 0.98);
    }
}

}  // namespace
}  // namespace routepref::matching
