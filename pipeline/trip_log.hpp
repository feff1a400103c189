#pragma once
// Stored trips and the graph: the one place edge ids become edge indices and back, trips of
// the store become MaxEnt trips, and the train split becomes a destination prior.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "graph/road_graph.hpp"
#include "maxent/likelihood.hpp"
#include "pipeline/network.hpp"
#include "predict/destination.hpp"
#include "store/database.hpp"

namespace routepref::pipeline {

// FNV-1a 64 of some bytes: recognises content stored before.
// FNV-1a; a hash of the bytes so far as `h` continues it (a file hashed chunk by chunk).
std::uint64_t content_hash(std::string_view bytes, std::uint64_t h = 14695981039346656037ull);

std::vector<std::string> edge_ids(const graph::RoadGraph& g,
                                  const std::vector<graph::EdgeIndex>& edges);
// Edge ids of stored trips -> edge indices of `g`. Throws if an id is missing.
std::vector<graph::EdgeIndex> edge_indices(const graph::RoadGraph& g,
                                           const std::vector<std::string>& ids);

// Stored trips as MaxEnt trips, whole.
std::vector<maxent::Trip> to_trips(const graph::RoadGraph& g,
                                   const std::vector<store::TripRow>& rows);
// Stored trips as demonstrations to learn from: one that reaches its last edge before the
// end (and loops back to it) is cut at that first arrival, where MaxEnt trips end.
std::vector<maxent::Trip> to_demonstrations(const graph::RoadGraph& g,
                                            const std::vector<store::TripRow>& rows);
// The network's stored trips of `split`, as demonstrations summarised for the likelihood
// (maxent::summarise), in id order. With a team of several processes, each reads and
// summarises only its share of them (the first process cuts the shares,
// Database::trip_shares) and then every process has all the summaries in that one order: the
// likelihood one process reading them all would make. `read_by_process`, where given, gets how
// many trips each process read. A trip that does not fit the network throws, naming its id.
std::vector<maxent::TripSummary> summarised_demonstrations(
    const store::Database& db, const Network& net, const std::string& split,
    const graph::FeatureMatrices& features, const maxent::Team* team = nullptr,
    std::vector<std::size_t>* read_by_process = nullptr);

// The destinations of the network's train split, counted per edge and smoothed.
predict::DestinationPrior prior_from_log(const store::Database& db, const Network& net);

// The source of the trips matched from a trace, and with it their split.
std::string trace_source(const store::TraceRow& trace);

// A trip's hash split (store::split_for of its key), as given when it is stored: the key is
// its source and its number within that source, or for trips matched from a stored trace the
// source alone, so that all of one trace's trips fall in one split.
std::string hash_split(const std::string& source, std::size_t index_in_source, bool from_trace);

}  // namespace routepref::pipeline
