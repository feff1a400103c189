#include "pipeline/trip_log.hpp"

#include <algorithm>
#include <stdexcept>

namespace routepref::pipeline {

using graph::EdgeIndex;

std::uint64_t content_hash(std::string_view bytes, std::uint64_t h) {
    for (unsigned char c : bytes) h = (h ^ c) * 1099511628211ull;
    return h;
}

std::vector<std::string> edge_ids(const graph::RoadGraph& g, const std::vector<EdgeIndex>& edges) {
    std::vector<std::string> ids;
    ids.reserve(edges.size());
    for (auto e : edges) ids.push_back(g.edge_id(e));
    return ids;
}

std::vector<EdgeIndex> edge_indices(const graph::RoadGraph& g,
                                    const std::vector<std::string>& ids) {
    std::vector<EdgeIndex> out;
    out.reserve(ids.size());
    for (const auto& id : ids) {
        const auto e = g.find_edge(id);
        if (!e)
            throw std::runtime_error("stored trip uses edge '" + id + "', which the network lacks");
        out.push_back(*e);
    }
    return out;
}

std::vector<maxent::Trip> to_trips(const graph::RoadGraph& g,
                                   const std::vector<store::TripRow>& rows) {
    std::vector<maxent::Trip> trips;
    trips.reserve(rows.size());
    for (const auto& r : rows) trips.push_back({edge_indices(g, r.edges)});
    return trips;
}

std::vector<maxent::Trip> to_demonstrations(const graph::RoadGraph& g,
                                            const std::vector<store::TripRow>& rows) {
    auto trips = to_trips(g, rows);
    for (auto& t : trips)
        t.edges.erase(std::find(t.edges.begin(), t.edges.end(), t.edges.back()) + 1, t.edges.end());
    return trips;
}

predict::DestinationPrior prior_from_log(const store::Database& db, const Network& net) {
    std::vector<double> counts(net.graph.num_edges(), 0.0);
    for (const auto& row : db.trips(net.fingerprint, "train"))
        if (auto e = net.graph.find_edge(row.edges.back())) counts[e->value()] += 1;
    return predict::DestinationPrior::from_counts(counts);
}

std::string trace_source(const store::TraceRow& trace) {
    return "trace:" + trace.file + "#" + trace.name;
}

std::string hash_split(const std::string& source, std::size_t index_in_source, bool from_trace) {
    return store::split_for(from_trace ? source : source + "#" + std::to_string(index_in_source));
}

}  // namespace routepref::pipeline
