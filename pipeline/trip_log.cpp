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

namespace {

// A trip cut at its first arrival at its last edge (a demonstration ends there).
std::vector<EdgeIndex> cut_at_arrival(std::vector<EdgeIndex> edges) {
    edges.erase(std::find(edges.begin(), edges.end(), edges.back()) + 1, edges.end());
    return edges;
}

// Every process's `mine` on every process, in process order: two exchanges, first the sizes.
std::vector<double> gathered(const maxent::Team& team, std::vector<double> mine,
                             std::vector<std::size_t>& sizes) {
    using Span = maxent::Team::Span;
    const auto parts = static_cast<std::size_t>(team.size());
    const auto rank = static_cast<std::size_t>(team.rank());
    std::vector<std::uint64_t> counts(parts, 0);
    counts[rank] = mine.size();
    std::vector<std::vector<Span>> from(parts);
    for (std::size_t r = 0; r < parts; ++r) from[r] = {{&counts[r], sizeof(std::uint64_t)}};
    team.share(from);
    std::vector<std::size_t> offset(parts + 1, 0);
    for (std::size_t r = 0; r < parts; ++r) offset[r + 1] = offset[r] + counts[r];
    std::vector<double> all(offset[parts]);
    std::copy(mine.begin(), mine.end(), all.begin() + static_cast<std::ptrdiff_t>(offset[rank]));
    for (std::size_t r = 0; r < parts; ++r)
        from[r] = {{all.data() + offset[r], counts[r] * sizeof(double)}};
    team.share(from);
    sizes.assign(counts.begin(), counts.end());
    return all;
}

}  // namespace

std::vector<maxent::Trip> to_demonstrations(const graph::RoadGraph& g,
                                            const std::vector<store::TripRow>& rows) {
    auto trips = to_trips(g, rows);
    for (auto& t : trips) t.edges = cut_at_arrival(std::move(t.edges));
    return trips;
}

std::vector<maxent::TripSummary> summarised_demonstrations(
    const store::Database& db, const Network& net, const std::string& split,
    const graph::FeatureMatrices& features, const maxent::Team* team,
    std::vector<std::size_t>* read_by_process) {
    const std::size_t parts = team ? static_cast<std::size_t>(team->size()) : 1;
    const std::size_t rank = team ? static_cast<std::size_t>(team->rank()) : 0;
    std::vector<store::TripRow> rows;
    if (parts == 1) {
        rows = db.trips(net.fingerprint, split);
    } else {  // the first process cuts the shares, for all
        std::vector<std::int64_t> bounds(parts + 1);
        if (rank == 0) bounds = db.trip_shares(net.fingerprint, split, parts);
        std::vector<std::vector<maxent::Team::Span>> from(parts);
        from[0] = {{bounds.data(), bounds.size() * sizeof(std::int64_t)}};
        team->share(from);
        rows = db.trips(net.fingerprint, split, bounds[rank], bounds[rank + 1]);
    }
    std::vector<maxent::TripSummary> summaries;
    summaries.reserve(rows.size());
    for (const auto& row : rows) {
        try {
            summaries.push_back(maxent::summarise(
                net.graph, features, cut_at_arrival(edge_indices(net.graph, row.edges))));
        } catch (const std::exception& e) {
            throw std::runtime_error("stored trip " + std::to_string(row.id) + ": " + e.what());
        }
    }
    if (parts == 1) {
        if (read_by_process) *read_by_process = {summaries.size()};
        return summaries;
    }
    // each summary as k + 3 doubles: origin, destination, moves (exact in a double), counts
    const auto k = static_cast<std::size_t>(features.size());
    std::vector<double> mine;
    mine.reserve(summaries.size() * (k + 3));
    for (const auto& t : summaries) {
        mine.insert(mine.end(), {static_cast<double>(t.origin), static_cast<double>(t.destination),
                                 static_cast<double>(t.moves)});
        if (t.moves == 0)
            mine.insert(mine.end(), k, 0.0);
        else
            mine.insert(mine.end(), t.counts.data(), t.counts.data() + t.counts.size());
    }
    std::vector<std::size_t> sizes;
    const auto all = gathered(*team, std::move(mine), sizes);
    if (read_by_process) {
        read_by_process->clear();
        for (auto n : sizes) read_by_process->push_back(n / (k + 3));
    }
    std::vector<maxent::TripSummary> out(all.size() / (k + 3));
    for (std::size_t i = 0; i < out.size(); ++i) {
        const double* r = all.data() + i * (k + 3);
        auto& t = out[i];
        t.origin = static_cast<std::uint32_t>(r[0]);
        t.destination = static_cast<std::uint32_t>(r[1]);
        t.moves = static_cast<std::size_t>(r[2]);
        if (t.moves > 0)
            t.counts = Eigen::Map<const Eigen::VectorXd>(r + 3, static_cast<Eigen::Index>(k));
    }
    return out;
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
