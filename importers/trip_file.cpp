#include "importers/trip_file.hpp"

#include <algorithm>
#include <pugixml.hpp>
#include <sstream>

#include "importers/sumo_net.hpp"

namespace routepref::importers {

namespace {

// '#' starts a comment at the start of a line or after a blank or comma; inside a word it is
// part of an edge id (SUMO splits OSM ways into "314415495#4", "314415495#5", ...).
std::string without_comment(const std::string& line) {
    for (std::size_t i = 0; i < line.size(); ++i)
        if (line[i] == '#' &&
            (i == 0 || line[i - 1] == ' ' || line[i - 1] == '\t' || line[i - 1] == ','))
            return line.substr(0, i);
    return line;
}

EdgeSequence resolve(const std::vector<std::string>& ids, const graph::RoadGraph& g,
                     const std::string& path, std::size_t line) {
    EdgeSequence seq;
    seq.line = line;
    for (const auto& id : ids) {
        const auto e = g.find_edge(id);
        if (!e)
            throw ParseError(path, line,
                             "unknown edge " + shown(id) + " (not a car edge of the network)");
        if (!seq.edges.empty() && !g.find_transition(seq.edges.back(), *e))
            throw ParseError(
                path, line,
                "no transition from '" + g.edge_id(seq.edges.back()) + "' to " + shown(id));
        seq.edges.push_back(*e);
    }
    if (seq.edges.empty()) throw ParseError(path, line, "empty trip");
    if (std::find(seq.edges.begin(), seq.edges.end() - 1, seq.edges.back()) != seq.edges.end() - 1)
        throw ParseError(path, line, "the trip passes its destination edge before the end");
    return seq;
}

std::vector<std::string> split_ids(const std::string& s) {
    std::string spaced = s;
    std::replace(spaced.begin(), spaced.end(), ',', ' ');
    std::istringstream words(spaced);
    std::vector<std::string> ids;
    for (std::string w; words >> w;) ids.push_back(w);
    return ids;
}

}  // namespace

std::vector<EdgeSequence> read_trip_file(const std::string& path, const graph::RoadGraph& g) {
    std::string text = read_maybe_gzipped(path);
    std::vector<EdgeSequence> out;
    const auto first = text.find_first_not_of(" \t\r\n");
    if (first != std::string::npos && text[first] == '<') {
        pugi::xml_document doc;
        const auto r = doc.load_buffer(text.data(), text.size());
        if (!r)
            throw ParseError(path, line_at_offset(text, r.offset),
                             std::string("malformed XML: ") + r.description());
        for (pugi::xml_node v : doc.child("routes").children("vehicle")) {
            const pugi::xml_node route = v.child("route");
            if (!route)
                throw ParseError(path, line_at_offset(text, v.offset_debug()),
                                 "vehicle " + shown(v.attribute("id").value()) +
                                     " has no <route> (routes referenced by id are not supported)");
            out.push_back(resolve(split_ids(route.attribute("edges").value()), g, path,
                                  line_at_offset(text, route.offset_debug())));
        }
        if (out.empty()) throw ParseError(path, 0, "no <vehicle><route edges=...> in the file");
        return out;
    }
    std::istringstream in(text);
    std::string line;
    for (std::size_t n = 1; std::getline(in, line); ++n) {
        line = without_comment(line);
        const auto ids = split_ids(line);
        if (!ids.empty()) out.push_back(resolve(ids, g, path, n));
    }
    return out;
}

}  // namespace routepref::importers
