#pragma once
// The server's query parser: a request's path parts and parameters turned into typed questions,
// or a Refusal with its HTTP status. No HTTP and no model here, so that the parser can be fuzzed
// on its own (fuzz/fuzz_readers.cpp's `query` target); server.cpp answers what comes out.
#include <cstddef>
#include <map>
#include <string>
#include <vector>

#include "graph/geometry.hpp"

namespace routepref::serve {

// A request the server refuses: its HTTP status (400 or 413 here), the error code and what was
// wrong. The message is valid UTF-8 (what the request gave is escaped where it is not) and
// echoes at most 64 bytes of any one value.
struct Refusal {
    int status;
    std::string code, message;
};
[[noreturn]] void refuse(int status, std::string code, std::string message);

// A request's query parameters, decoded (httplib::Params is this type).
using Params = std::multimap<std::string, std::string>;

struct QueryLimits {
    int max_alternatives = 10;
    std::size_t max_points = 1000;
};

// GET /route/v1/{model}/{coordinates}?alternatives=K&geometries=geojson
struct RouteQuery {
    graph::GpsPoint from, to;  // finite, on the globe
    int alternatives = 1;      // in [1, max_alternatives]; 1 for the baselines
    bool baseline = false;     // {model} is `fastest` or `shortest`
};
RouteQuery parse_route_query(const std::string& model, const std::string& coordinates,
                             const Params& params, const QueryLimits& limits);

// GET /destination/v1/{model}/{coordinates}?k=5&cell=250 or /destination/v1/{model}?edges=A,B
// Exactly one of `fixes` and `edge_ids` is non-empty.
struct DestinationQuery {
    std::vector<graph::GpsPoint> fixes;  // the trip so far as coordinates, at most max_points
    std::vector<std::string> edge_ids;   // or as edges, at most max_points
    int k = 5;                           // in [1, 100]
    int cell_m = 250;                    // in [10, 100000]
};
DestinationQuery parse_destination_query(const std::string& coordinates, const Params& params,
                                         const QueryLimits& limits);

// GET /nearest/v1/{lon},{lat}: one point.
graph::GpsPoint parse_nearest_query(const std::string& coordinates);

}  // namespace routepref::serve
