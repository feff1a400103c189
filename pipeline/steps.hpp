#pragma once
// The steps the commands chain on the trip log: sample trips from a profile, match the stored
// GPS traces, train a model. Each reads and writes the store, shows progress on stderr and
// returns a report; `to_json` is the report's one documented form.
#include <cstdint>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "importers/trace_split.hpp"
#include "matching/map_matcher.hpp"
#include "maxent/trainer.hpp"
#include "pipeline/network.hpp"
#include "pipeline/profile.hpp"
#include "store/database.hpp"

namespace routepref::pipeline {

// Default model features: time, road classes drivers are known to avoid, lights and turns.
extern const std::vector<std::string> kDefaultFeatures;

struct SampleReport {
    std::size_t added = 0;
    std::string source;
    double mean_edges = 0;
    nlohmann::json to_json() const;
};
// Samples trips from a profile and stores them (nothing if this sample is stored already).
SampleReport sample_into(store::Database& db, const Network& net, const Profile& p, std::size_t n,
                         std::uint64_t seed, double min_distance_m);

struct MatchReport {
    std::size_t traces = 0, trips = 0, points = 0;
    std::size_t matched_points = 0;    // on a matched span (between its first and last fix)
    std::size_t unmatched_points = 0;  // inside the map: near no road, or outliers
    std::size_t outside_points = 0;    // beyond the network's area
    std::size_t breaks = 0, outliers = 0, single_edge_spans = 0;
    double mean_confidence = 0, points_per_second = 0, peak_rss_mb = 0;
    nlohmann::json to_json() const;
};
// Matches every stored trace not yet matched on `net`, cut into trips at stops and gaps, and
// stores the trips and matches in one transaction.
MatchReport match_stored_traces(store::Database& db, const Network& net,
                                const matching::MatchOptions& matcher,
                                const importers::SplitOptions& split);

// Which trips train, choose λ (validation) and test. By hash: the split each trip was stored
// with (80 / 10 / 10 % by its key, pipeline::hash_split), the same whatever else is stored. By
// time: the earliest trips train, the next ones validate and the latest test, as a model
// deployed today is judged on trips it could not have seen; every trip needs a start time.
struct SplitSettings {
    std::string by = "time";              // time | hash
    double validation = 0.1, test = 0.1;  // shares of the trips (by time)
};
struct SplitReport {
    std::string by;
    std::size_t train = 0, validation = 0, test = 0;
    // by time: the start time (s) of the first validation and the first test trip
    std::optional<double> validation_from, test_from;
    nlohmann::json to_json() const;
};
// Moves the network's trips to their splits in one transaction. Throws std::invalid_argument
// for --by time when a trip has no times (naming how many and one source), or for shares
// outside [0, 1) that leave no train trip.
SplitReport assign_splits(store::Database& db, const Network& net, const SplitSettings& s);

struct TrainSettings {
    std::string model;                  // the name it is stored under
    std::string learner = "maxent";     // baselines::learner_names()
    std::vector<std::string> features;  // empty: kDefaultFeatures
    std::optional<double> l2;           // none: chosen on the validation split from a grid
    int max_iterations = 200;
    int threads = 0;  // 0: all cores
    // The validation NLL after every iteration in the history (what `plot training` draws):
    // one more factorisation per iteration, about +55 % training time on Porto. Off: NaN there.
    bool validation_history = false;
    // A file to keep the run's state in after every iteration and to resume from when it is
    // there (removed once the model is saved); empty: none.
    std::string checkpoint;
};
struct TrainReport {
    store::ModelRow model;  // as stored
    std::string status, message;
    int iterations = 0, evaluations = 0;
    double seconds = 0;
    std::size_t train_trips = 0, validation_trips = 0;
    double train_nll_per_trip = 0;
    std::optional<double> validation_nll_per_trip;  // none without validation trips
    double projected_gradient_norm = 0, move_cost = 0;
    std::vector<std::pair<double, double>> l2_grid;  // (l2, validation NLL per trip) tried
    // Per feature, from the observed information of the train trips at the estimate and the
    // penalty (maxent/information.hpp); NaN for a weight the trips do not identify at all.
    std::vector<double> standard_errors;
    // What a learner other than MaxEnt reported (its iterations, distances, ...).
    nlohmann::json learner_report;
    // Per l2 tried (the one given, or each of the grid): loss, gradient norm and validation
    // NLL per trip after every iteration.
    std::vector<std::pair<double, std::vector<maxent::IterationRecord>>> history;
    // MaxEnt: how many of the train trips each process of the team read (one process: all).
    std::vector<std::size_t> trips_read_by_process;
    // The metrics stored with the model.
    nlohmann::json to_json() const;
};
// Trains on the network's stored train split with settings.learner and saves the model.
// Throws if MaxEnt training hit a numerical problem; a model that did not converge is saved
// with that status. The other learners (baselines/) take the same features and trips; their
// reports have no λ grid, history or standard errors.
// How a training run is carried out: by default here, reporting progress on stderr and
// saving the model; a distributed run (mpi/) brings its evaluator, and only its first
// process reports and saves.
// The checkpoint of a training run (JSON): `key` names the run (model, network, features,
// λ grid); reading a missing file gives a fresh start, one of another run is refused.
maxent::L2Checkpoint read_checkpoint(const std::string& path, const nlohmann::json& key);
void write_checkpoint(const std::string& path, const nlohmann::json& key,
                      const maxent::L2Checkpoint& c);

struct TrainRun {
    maxent::Evaluator evaluator;
    // the processes that read their shares of the trips and make the factor patterns together
    const maxent::Team* team = nullptr;
    bool save = true;
    std::ostream* progress = &std::cerr;
};
TrainReport train_into(store::Database& db, const Network& net, const TrainSettings& settings,
                       const TrainRun& run = {});

}  // namespace routepref::pipeline
