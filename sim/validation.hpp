#pragma once
// The validation experiment: drivers with a known profile in SUMO, their noisy traces through
// the same trip log, matcher and trainer as real GPS data, and a check that what was learned
// is what was put in. `routepref validate` and `routepref demo` print its report.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "importers/trace_split.hpp"
#include "matching/map_matcher.hpp"
#include "pipeline/network.hpp"
#include "pipeline/profile.hpp"
#include "pipeline/steps.hpp"
#include "predict/evaluation.hpp"
#include "sim/harness.hpp"
#include "store/database.hpp"

namespace routepref::sim {

// What to simulate: vehicles whose routes are sampled from a profile, and their GPS.
struct SimulationPlan {
    std::size_t vehicles = 1000;
    std::uint64_t seed = 1;
    double min_distance_m = 500;  // least straight-line origin-destination distance
    double max_distance_m = 0;    // most (0: any); long trips on big networks train slowly
    double depart_every_s = 5;    // vehicle i departs at i * this (denser jams DRT: teleports)
    NoiseModel noise;
};

struct SimulationReport {
    store::TraceFileRow file;  // the simulation as a stored trace file
    std::size_t vehicles = 0, stored = 0, not_arrived = 0, teleported = 0;
    bool already_stored = false;  // the same simulation was stored before: nothing added
    nlohmann::json to_json() const;
};
// Samples loop-free routes from the profile, drives them in SUMO and stores the noisy traces
// in the trip log (as imported GPS would be) with the realised routes beside them.
SimulationReport simulate_into(store::Database& db, const pipeline::Network& net,
                               const pipeline::Profile& profile, const SimulationPlan& plan);

struct ValidationSettings {
    SimulationPlan simulation;
    matching::MatchOptions matcher;
    importers::SplitOptions split;
    std::string model;         // default: "validate-" + the profile's name
    std::optional<double> l2;  // none: chosen on the validation split
    int max_iterations = 200;
    int threads = 0;
    bool drive_again = true;  // drive the test trips' routes in SUMO
};

struct Driven {
    std::size_t vehicles = 0, arrived = 0;
    double mean_travel_time_s = 0;  // of those that arrived
};

struct ValidationReport {
    std::string network, profile;
    NoiseModel noise;
    SimulationReport simulation;
    pipeline::MatchReport matching;
    double true_length_matched = 0;  // share of the true routes' length the matched trips cover
    pipeline::TrainReport training;
    std::vector<std::string> features;
    std::vector<double> truth, learned;  // weights, ordered as features
    double cosine = 0;                   // cos(learned, truth)
    // Held-out test trips' true routes: learned, true_profile (with NLL), shortest_time.
    std::vector<predict::RouteMetrics> routes;
    // After half of each test trip; empty with `destinations_error` set when the model's Z
    // diverges.
    std::vector<predict::DestinationMetrics> destinations;
    std::string destinations_error;
    // The test trips driven in SUMO: the demonstrations, the learned and the fastest routes.
    std::optional<Driven> driven_demonstrations, driven_learned, driven_shortest_time;
    bool reproduces_drivers = false;
    std::vector<std::string> reasons;  // why not
    double simulation_seconds = 0, matching_seconds = 0, training_seconds = 0, seconds = 0;
    nlohmann::json to_json() const;
};

// simulate -> match -> train -> evaluate on the true routes of the test split, and with
// `drive_again` the demonstrations, learned and shortest-time routes driven in SUMO.
ValidationReport validate(store::Database& db, const pipeline::Network& net,
                          const pipeline::Profile& profile, const ValidationSettings& settings);

// The verdict's rules, on their own: cosine >= 0.95, distance match >= 0.9 and at least 0.05
// above shortest time. Returns the reasons the learned preferences fail (empty: they pass).
std::vector<std::string> verdict_reasons(double cosine, double distance_match_learned,
                                         double distance_match_shortest_time);

}  // namespace routepref::sim
