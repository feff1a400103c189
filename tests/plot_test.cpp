// The figures on SUMO's DRT network, read back with an XML parser: one path per edge, every
// colour one of the legend's classes, and the class of an edge whose cost is set by hand;
// the routes, the heat classes of a posterior given by hand, the series, bars, whiskers and
// marks of the charts.
#include <gtest/gtest.h>

#include <cmath>
#include <pugixml.hpp>
#include <set>

#include "importers/network.hpp"
#include "plot/figures.hpp"

namespace routepref::plot {
namespace {

using graph::EdgeIndex;

const graph::RoadGraph& drt() {
    static const graph::RoadGraph g = [] {
        importers::Diagnostics diag;
        return importers::load_network("/usr/share/sumo/tools/game/DRT/osm.net.xml", {"passenger"},
                                       diag);
    }();
    return g;
}

pugi::xml_document parse(const std::string& svg) {
    pugi::xml_document doc;
    const auto ok = doc.load_string(svg.c_str());
    EXPECT_TRUE(ok) << ok.description();
    EXPECT_STREQ(doc.first_child().name(), "svg");
    return doc;
}

pugi::xml_node group(const pugi::xml_document& doc, const char* id) {
    return doc.find_node([&](pugi::xml_node n) {
        return std::string(n.name()) == "g" && std::string(n.attribute("id").value()) == id;
    });
}

std::size_t count(pugi::xml_node g, const char* element) {
    std::size_t n = 0;
    for (auto c : g.children(element)) n += c ? 1 : 0;
    return n;
}

std::set<std::string> hexes(const std::vector<Rgb>& classes) {
    std::set<std::string> out;
    for (const auto& c : classes) out.insert(c.hex());
    return out;
}

TEST(Plot, CostMapColoursEveryEdgeByItsClass) {
    const auto& g = drt();
    const auto n = g.num_edges();
    Eigen::VectorXd ec(n), tc = Eigen::VectorXd::Zero(g.num_transitions());
    for (std::size_t e = 0; e < n; ++e) ec[e] = 0.5 * g.travel_time_s(EdgeIndex(e));
    ec[7] *= 2;     // twice as dear as its travel time says: class "x 2"
    ec[11] /= 4.5;  // below a quarter: the lowest class
    tc[3] = 2, tc[5] = 1;
    const auto doc = parse(cost_map(g, ec, tc, "costs"));
    const auto edges = group(doc, "edges");
    ASSERT_EQ(count(edges, "path"), n);
    const auto legend = hexes(diverging_classes());
    std::size_t i = 0;
    for (auto p : edges.children("path")) {
        const std::string colour = p.attribute("stroke").value();
        EXPECT_TRUE(legend.count(colour)) << colour;
        const auto want = i == 7    ? diverging_classes()[6]
                          : i == 11 ? diverging_classes()[0]
                                    : diverging_classes()[4];
        EXPECT_EQ(colour, want.hex()) << "edge " << i;
        ++i;
    }
    // the two turns with a cost are marked, the dearer one larger
    const auto spots = group(doc, "turn-hot-spots");
    ASSERT_EQ(count(spots, "circle"), 2u);
    EXPECT_GT(spots.first_child().attribute("r").as_double(),
              spots.last_child().attribute("r").as_double());
    EXPECT_TRUE(group(doc, "scale-bar"));
    EXPECT_EQ(count(group(doc, "legend"), "rect"), 9u);
}

TEST(Plot, RouteMapDrawsEachRouteWithItsLegend) {
    const auto& g = drt();
    const auto first = EdgeIndex(0);
    const auto second = EdgeIndex(g.transition_targets()[g.first_out()[0]]);
    const std::vector<DrawnRoute> routes = {{{first, second}, "driven", series_colour(0), 6, false},
                                            {{first}, "model: p = 0.5", series_colour(1), 3, false},
                                            {{second}, "fastest", series_colour(2), 3, true}};
    const auto doc = parse(route_map(g, routes, "routes"));
    // zoomed in on two edges: part of the network, clipped to the map
    const auto network = count(group(doc, "network"), "path");
    EXPECT_GT(network, 2u);
    EXPECT_LT(network, g.num_edges());
    EXPECT_STREQ(group(doc, "network").attribute("clip-path").value(), "url(#map-box)");
    const auto drawn = group(doc, "routes");
    ASSERT_EQ(count(drawn, "path"), 3u);
    EXPECT_EQ(std::string(drawn.child("path").attribute("stroke").value()), "#000000");
    EXPECT_STREQ(drawn.find_child_by_attribute("path", "stroke", "#1f77b4")
                     .attribute("stroke-dasharray")
                     .value(),
                 "8 5");
    EXPECT_EQ(count(drawn, "circle"), 2u);  // start and end
    std::set<std::string> labels;
    for (auto t : group(doc, "legend").children("text")) labels.insert(t.text().get());
    EXPECT_TRUE(labels.count("model: p = 0.5"));
    EXPECT_TRUE(labels.count("driven"));
}

TEST(Plot, DestinationHeatClassesFollowTheProbabilities) {
    const auto& g = drt();
    std::vector<double> p(g.num_edges(), 0.0);
    p[10] = 0.5, p[11] = 0.3, p[12] = 0.06, p[13] = 0.0004;  // top, 60 %, 12 %, below 0.1 %
    const auto doc = parse(destination_map(g, {EdgeIndex(1), EdgeIndex(2)}, p, "destination"));
    const auto heat = group(doc, "posterior");
    ASSERT_EQ(count(heat, "path"), 3u);  // the 0.04 % edge is not coloured
    std::multiset<std::string> colours;
    for (auto path : heat.children("path")) colours.insert(path.attribute("stroke").value());
    EXPECT_EQ(colours.count(heat_classes()[5].hex()), 2u);  // 100 % and 60 %
    EXPECT_EQ(colours.count(heat_classes()[3].hex()), 1u);  // 12 %: "10 % - 20 %"
    EXPECT_EQ(count(group(doc, "observed"), "path"), 1u);
}

TEST(Plot, ChartsHaveASeriesPerRunAndABarPerValue) {
    std::vector<TrainingRun> runs(2);
    runs[0] = {0, {3, 2, 1.5}, {1, 0.1, 0.01}, {2.5, 2.2, 2.1}};
    runs[1] = {1, {3, 2.5}, {1, 0.5}, {NAN, NAN}};  // no validation NLL: no line
    const auto training = parse(training_chart(runs, "training"));
    std::size_t lines = 0;
    for (int p = 1; p <= 3; ++p)
        lines += count(group(training, ("panel-" + std::to_string(p)).c_str()), "path");
    EXPECT_EQ(lines, 5u);

    std::vector<Weight> w = {{"a", 1.0, 0.8, 1.2, 1.1}, {"b", 0.5, NAN, NAN, std::nullopt}};
    const auto weights = parse(weights_chart(w, "weights", "95 %"));
    const auto bars = group(weights, "weights");
    std::size_t n_bars = 0, n_truth = 0;
    for (auto r : bars.children("rect"))
        n_bars += std::string(r.attribute("class").value()) == "bar";
    for (auto l : bars.children("line"))
        n_truth += std::string(l.attribute("class").value()) == "truth";
    EXPECT_EQ(n_bars, 2u);
    EXPECT_EQ(n_truth, 1u);

    const auto eval =
        parse(metric_bars({"m1", "m2"}, {{"x", {0.5, 0.25}}, {"y", {0.75, NAN}}}, "eval"));
    std::size_t eval_bars = 0;
    for (auto r : group(eval, "bars").children("rect"))
        eval_bars += std::string(r.attribute("class").value()) == "bar";
    EXPECT_EQ(eval_bars, 3u);
}

TEST(Plot, SameInputSameBytes) {
    const auto& g = drt();
    Eigen::VectorXd ec(g.num_edges());
    for (std::size_t e = 0; e < g.num_edges(); ++e) ec[e] = g.travel_time_s(EdgeIndex(e));
    const Eigen::VectorXd tc = Eigen::VectorXd::Zero(g.num_transitions());
    EXPECT_EQ(cost_map(g, ec, tc, "a"), cost_map(g, ec, tc, "a"));
}

}  // namespace
}  // namespace routepref::plot
