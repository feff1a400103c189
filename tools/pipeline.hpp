#pragma once
// The steps the commands chain (sample, simulate, match, train) and the conversions between
// stored trips and the graph. Each step reads and writes the store; progress goes to stderr.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "graph/road_graph.hpp"
#include "importers/map_matcher.hpp"
#include "importers/trace_split.hpp"
#include "maxent/likelihood.hpp"
#include "predict/destination.hpp"
#include "store/database.hpp"
#include "tools/common.hpp"

namespace routepref::tools {

// Default model features: time, road classes drivers are known to avoid, lights and turns.
extern const std::vector<std::string> kDefaultFeatures;

// FNV-1a 64 of some bytes: recognises content stored before.
std::uint64_t content_hash(std::string_view bytes);

std::vector<std::string> edge_ids(const graph::RoadGraph& g,
                                  const std::vector<std::uint32_t>& edges);
// Stored trips as MaxEnt trips: one that reaches its last edge before the end is cut there.
std::vector<maxent::Trip> to_trips(const graph::RoadGraph& g,
                                   const std::vector<store::TripRow>& rows);
// The destinations of the train split, counted per edge and smoothed.
predict::DestinationPrior prior_from_log(const store::Database& db, const graph::RoadGraph& g);

struct SampleSummary {
    std::size_t added = 0;
    std::string source;
    double mean_edges = 0;
};
// Samples trips from a profile and stores them (nothing if this sample is stored already).
SampleSummary sample_into(store::Database& db, const graph::RoadGraph& g, const std::string& net,
                          const Profile& p, std::size_t n, std::uint64_t seed, double min_distance);

// Trains on the stored train split (l2 given, or chosen on the validation split) and saves
// the model. Throws if training hit a numerical problem.
store::ModelRow train_into(store::Database& db, const graph::RoadGraph& g, const std::string& net,
                           const std::string& name, const std::vector<std::string>& names,
                           std::optional<double> l2_given, int max_iterations, int threads);

// Matches every stored trace not yet matched on `net`, cut into trips at stops and gaps, and
// stores the trips and matches in one transaction. Returns the summary (trips, points,
// unmatched points, breaks, outliers, mean confidence, points per second, peak memory).
nlohmann::json match_stored_traces(store::Database& db, const graph::RoadGraph& g,
                                   const std::string& net, const importers::MatchOptions& matcher,
                                   const importers::SplitOptions& split);

// The source of the trips matched from a trace, and with it their split.
std::string trace_source(const store::TraceRow& trace);

}  // namespace routepref::tools
