#include "serve/query.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <string_view>

#include "importers/diagnostics.hpp"

namespace routepref::serve {

// A message echoes what the request gave (an edge id, a model name); bytes that are not
// UTF-8 are escaped, or the JSON answer could not be written at all.
void refuse(int status, std::string code, std::string message) {
    if (!importers::valid_utf8(message)) message = importers::escaped(message, 500);
    throw Refusal{status, std::move(code), std::move(message)};
}

namespace {

// The parts of `text` between `separator`s, at most `limit` of them ("" is one empty part).
std::vector<std::string_view> split(const std::string& text, char separator, std::size_t limit,
                                    const char* what) {
    std::vector<std::string_view> parts;
    std::size_t start = 0;
    while (start <= text.size()) {
        const auto end = std::min(text.find(separator, start), text.size());
        if (parts.size() == limit)
            refuse(413, "TooBig", "more than " + std::to_string(limit) + " " + what);
        parts.emplace_back(text.data() + start, end - start);
        start = end + 1;
    }
    return parts;
}

// "lon,lat;lon,lat;..." -> points; strict numbers, finite, on the globe, at most `limit`.
std::vector<graph::GpsPoint> parse_coordinates(const std::string& text, std::size_t limit) {
    std::vector<graph::GpsPoint> out;
    for (const auto pair : split(text, ';', limit, "coordinates")) {
        const auto at = graph::parse_lonlat(pair);
        if (!at)
            refuse(400, "InvalidQuery",
                   "coordinate " + std::to_string(out.size() + 1) + " '" +
                       std::string(pair.substr(0, 64)) + "' is not LON,LAT");
        const double lon = at->lon, lat = at->lat;
        if (!std::isfinite(lon) || !std::isfinite(lat) || std::abs(lon) > 180 || std::abs(lat) > 90)
            refuse(400, "InvalidQuery",
                   "coordinate " + std::to_string(out.size() + 1) +
                       " is not a finite point on the globe");
        out.push_back({lon, lat, 0});
    }
    return out;
}

const std::string* param(const Params& params, const char* name) {
    const auto it = params.find(name);
    return it == params.end() ? nullptr : &it->second;
}

// A whole number in [lo, hi] from a query parameter, or `fallback` when absent.
int int_param(const Params& params, const char* name, int fallback, int lo, int hi) {
    const auto* v = param(params, name);
    if (!v) return fallback;
    int n = 0;
    const auto r = std::from_chars(v->data(), v->data() + v->size(), n);
    if (r.ec != std::errc() || r.ptr != v->data() + v->size())
        refuse(400, "InvalidOptions",
               std::string(name) + " '" + v->substr(0, 32) + "' is not a whole number");
    if (n < lo || n > hi)
        refuse(400, "InvalidOptions",
               std::string(name) + " must lie in [" + std::to_string(lo) + ", " +
                   std::to_string(hi) + "]");
    return n;
}

}  // namespace

RouteQuery parse_route_query(const std::string& model, const std::string& coordinates,
                             const Params& params, const QueryLimits& limits) {
    if (const auto* g = param(params, "geometries"); g && *g != "geojson")
        refuse(400, "InvalidOptions", "geometries: only geojson");
    RouteQuery q;
    q.alternatives = int_param(params, "alternatives", 1, 1, limits.max_alternatives);
    q.baseline = model == "fastest" || model == "shortest";
    const auto pts = parse_coordinates(coordinates, limits.max_points);
    if (pts.size() != 2) refuse(400, "InvalidQuery", "a route needs exactly two coordinates");
    if (q.baseline && q.alternatives != 1)
        refuse(400, "InvalidOptions",
               "alternatives come from a model's route distribution, not from " + model);
    q.from = pts[0], q.to = pts[1];
    return q;
}

DestinationQuery parse_destination_query(const std::string& coordinates, const Params& params,
                                         const QueryLimits& limits) {
    DestinationQuery q;
    q.k = int_param(params, "k", 5, 1, 100);
    q.cell_m = int_param(params, "cell", 250, 10, 100000);
    if (const auto* ids = param(params, "edges")) {
        if (!coordinates.empty())
            refuse(400, "InvalidQuery",
                   "give the trip so far as coordinates or as edges, not both");
        for (const auto id : split(*ids, ',', limits.max_points, "edges")) {
            if (id.empty())
                refuse(400, "InvalidQuery",
                       "edge " + std::to_string(q.edge_ids.size() + 1) + " of ?edges= is empty");
            q.edge_ids.emplace_back(id);
        }
    } else {
        if (coordinates.empty())
            refuse(400, "InvalidQuery", "the trip so far: coordinates or ?edges=");
        q.fixes = parse_coordinates(coordinates, limits.max_points);
    }
    return q;
}

graph::GpsPoint parse_nearest_query(const std::string& coordinates) {
    return parse_coordinates(coordinates, 1).front();
}

}  // namespace routepref::serve
