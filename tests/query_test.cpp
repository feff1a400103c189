// The server's query parser (serve/query.hpp) on hand-made requests: what it accepts, and the
// status, code and message of what it refuses.
#include "serve/query.hpp"

#include <gtest/gtest.h>

#include <string>

namespace routepref::serve {
namespace {

// The refusal a call throws, or a failure when it accepts.
template <class F>
Refusal refusal(F&& parse) {
    try {
        parse();
    } catch (const Refusal& r) {
        return r;
    }
    ADD_FAILURE() << "accepted";
    return {};
}

TEST(RouteQuery, ReadsTwoPointsAndAlternatives) {
    const auto q = parse_route_query("p", "13.5,52.25;-8.625,41.5", {{"alternatives", "3"}}, {});
    EXPECT_EQ(q.from.lon, 13.5);
    EXPECT_EQ(q.from.lat, 52.25);
    EXPECT_EQ(q.to.lon, -8.625);
    EXPECT_EQ(q.to.lat, 41.5);
    EXPECT_EQ(q.alternatives, 3);
    EXPECT_FALSE(q.baseline);
    EXPECT_EQ(parse_route_query("fastest", "1,2;3,4", {}, {}).alternatives, 1);
    EXPECT_TRUE(parse_route_query("shortest", "1,2;3,4", {{"geometries", "geojson"}}, {}).baseline);
}

TEST(RouteQuery, RefusesWhatIsNotARoute) {
    struct Case {
        std::string model, coordinates;
        Params params;
        int status;
        std::string code, message;
    };
    const Case cases[] = {
        {"p", "1,2", {}, 400, "InvalidQuery", "a route needs exactly two coordinates"},
        {"p", "1,2;3,4;5,6", {}, 400, "InvalidQuery", "a route needs exactly two coordinates"},
        {"p", "1,2;x,4", {}, 400, "InvalidQuery", "coordinate 2 'x,4' is not LON,LAT"},
        {"p", "1,2;", {}, 400, "InvalidQuery", "coordinate 2 '' is not LON,LAT"},
        {"p",
         "1,91;3,4",
         {},
         400,
         "InvalidQuery",
         "coordinate 1 is not a finite point on the globe"},
        {"p",
         "1,2;180.5,4",
         {},
         400,
         "InvalidQuery",
         "coordinate 2 is not a finite point on the globe"},
        {"p",
         "nan,2;3,4",
         {},
         400,
         "InvalidQuery",
         "coordinate 1 is not a finite point on the globe"},
        {"p",
         "1,2;3,inf",
         {},
         400,
         "InvalidQuery",
         "coordinate 2 is not a finite point on the globe"},
        {"p",
         "1,2;3,4",
         {{"alternatives", "0"}},
         400,
         "InvalidOptions",
         "alternatives must lie in [1, 10]"},
        {"p",
         "1,2;3,4",
         {{"alternatives", "3x"}},
         400,
         "InvalidOptions",
         "alternatives '3x' is not a whole number"},
        {"p",
         "1,2;3,4",
         {{"alternatives", "99999999999"}},
         400,
         "InvalidOptions",
         "alternatives '99999999999' is not a whole number"},
        {"p",
         "1,2;3,4",
         {{"geometries", "polyline"}},
         400,
         "InvalidOptions",
         "geometries: only geojson"},
        {"fastest",
         "1,2;3,4",
         {{"alternatives", "2"}},
         400,
         "InvalidOptions",
         "alternatives come from a model's route distribution, not from fastest"},
    };
    for (const auto& c : cases) {
        const auto r = refusal([&] { parse_route_query(c.model, c.coordinates, c.params, {}); });
        EXPECT_EQ(r.status, c.status) << c.coordinates;
        EXPECT_EQ(r.code, c.code) << c.coordinates;
        EXPECT_EQ(r.message, c.message) << c.coordinates;
    }
}

TEST(RouteQuery, CountsCoordinatesAgainstTheLimit) {
    const QueryLimits limits{10, 3};
    const auto r = refusal([&] { parse_route_query("p", "1,2;1,2;1,2;1,2", {}, limits); });
    EXPECT_EQ(r.status, 413);
    EXPECT_EQ(r.code, "TooBig");
    EXPECT_EQ(r.message, "more than 3 coordinates");
}

TEST(DestinationQuery, ReadsFixesOrEdges) {
    const auto fixes = parse_destination_query("1,2;3,4;5,6", {{"k", "7"}, {"cell", "10"}}, {});
    ASSERT_EQ(fixes.fixes.size(), 3u);
    EXPECT_EQ(fixes.fixes[2].lon, 5);
    EXPECT_TRUE(fixes.edge_ids.empty());
    EXPECT_EQ(fixes.k, 7);
    EXPECT_EQ(fixes.cell_m, 10);
    const auto edges = parse_destination_query("", {{"edges", "a,b b,-c"}}, {});
    EXPECT_EQ(edges.edge_ids, (std::vector<std::string>{"a", "b b", "-c"}));
    EXPECT_TRUE(edges.fixes.empty());
    EXPECT_EQ(edges.k, 5);
    EXPECT_EQ(edges.cell_m, 250);
}

TEST(DestinationQuery, RefusesWhatIsNotATripSoFar) {
    EXPECT_EQ(refusal([] { parse_destination_query("", {}, {}); }).message,
              "the trip so far: coordinates or ?edges=");
    EXPECT_EQ(refusal([] {
                  parse_destination_query("1,2", {{"edges", "a"}}, {});
              }).message,
              "give the trip so far as coordinates or as edges, not both");
    EXPECT_EQ(refusal([] {
                  parse_destination_query("", {{"edges", "a,,b"}}, {});
              }).message,
              "edge 2 of ?edges= is empty");
    EXPECT_EQ(refusal([] {
                  parse_destination_query("", {{"edges", "a"}, {"k", "101"}}, {});
              }).message,
              "k must lie in [1, 100]");
    EXPECT_EQ(refusal([] {
                  parse_destination_query("", {{"edges", "a"}, {"cell", "9"}}, {});
              }).message,
              "cell must lie in [10, 100000]");
    const auto big = refusal([] { parse_destination_query("", {{"edges", "a,b,c"}}, {10, 2}); });
    EXPECT_EQ(big.status, 413);
    EXPECT_EQ(big.message, "more than 2 edges");
}

TEST(NearestQuery, ReadsOnePoint) {
    EXPECT_EQ(parse_nearest_query("-8.6,41.15").lat, 41.15);
    EXPECT_EQ(refusal([] { parse_nearest_query("1,2;3,4"); }).message, "more than 1 coordinates");
    EXPECT_EQ(refusal([] { parse_nearest_query(""); }).message, "coordinate 1 '' is not LON,LAT");
}

TEST(QueryRefusal, EscapesBytesThatAreNotUtf8) {
    const auto r = refusal([] { parse_route_query("p", "\xff\xfe,1;2,3", {}, {}); });
    EXPECT_EQ(r.message, "coordinate 1 '\\xff\\xfe,1' is not LON,LAT");
}

}  // namespace
}  // namespace routepref::serve
