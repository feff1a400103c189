// Learned costs into SUMO: duarouter, given the weights file of a model (-x routepref,
// --weights.minor-penalty 0), must choose routepref's most likely routes. The model has edge
// features only, since SUMO weights cannot carry turn costs.
#include "predict/sumo_weights.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <pugixml.hpp>
#include <random>
#include <sstream>

#include "predict/route_model.hpp"
#include "tests/drt_profile.hpp"

namespace routepref::predict {
namespace {

using graph::EdgeIndex;

TEST(SumoWeights, DuarouterFollowsTheModelsMostLikelyRoutes) {
    ASSERT_TRUE(std::filesystem::exists(testing::kDrtNet)) << "run scripts/setup.sh";
    const auto g = testing::drt_graph();
    const auto f =
        graph::compute_features(g, {"travel_time", "traffic_light", "class_residential", "length"});
    const RouteModel model(g, f, (Eigen::VectorXd(4) << 0.1, 1.0, 0.8, 0.004).finished());
    const auto dir = std::filesystem::temp_directory_path() / "routepref_sumo_weights";
    std::filesystem::create_directories(dir);
    {
        std::ofstream w(dir / "weights.xml");
        write_sumo_weights(w, g, model.edge_cost());
    }
    const auto comp = graph::strong_components(g);
    std::mt19937 rng(17);
    std::vector<std::pair<EdgeIndex, EdgeIndex>> pairs;
    while (pairs.size() < 40) {
        const EdgeIndex a(rng() % g.num_edges()), b(rng() % g.num_edges());
        if (a != b && comp.component[a.value()] == 0 && comp.component[b.value()] == 0)
            pairs.emplace_back(a, b);
    }
    {
        std::ofstream t(dir / "trips.xml");
        t << "<routes>\n";
        for (std::size_t i = 0; i < pairs.size(); ++i)
            t << "  <trip id=\"" << i << "\" depart=\"" << i << "\" from=\""
              << g.edge_id(pairs[i].first) << "\" to=\"" << g.edge_id(pairs[i].second) << "\"/>\n";
        t << "</routes>\n";
    }
    const std::string cmd =
        "cd " + dir.string() + " && SUMO_HOME=/usr/share/sumo duarouter -n " + testing::kDrtNet +
        " --route-files trips.xml -w weights.xml -x routepref --weights.minor-penalty 0"
        " -o routes.rou.xml --no-step-log --no-warnings > duarouter.log 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << "duarouter failed";
    pugi::xml_document doc;
    ASSERT_TRUE(doc.load_file((dir / "routes.rou.xml").c_str()));
    int compared = 0;
    for (pugi::xml_node v : doc.child("routes").children("vehicle")) {
        const auto i = std::stoul(v.attribute("id").value());
        std::vector<std::string> theirs;
        std::istringstream words(v.child("route").attribute("edges").value());
        for (std::string s; words >> s;) theirs.push_back(s);
        const auto path = model.most_likely(pairs[i].first, pairs[i].second);
        ASSERT_TRUE(path);
        std::vector<std::string> ours;
        for (auto e : path->edges) ours.push_back(g.edge_id(e));
        EXPECT_EQ(ours, theirs) << "pair " << i;
        ++compared;
    }
    EXPECT_EQ(compared, 40);
}

}  // namespace
}  // namespace routepref::predict
