#pragma once
// The SUMO harness (libsumo, in process): loads a network, inserts vehicles on given routes,
// steps the simulation and records, per vehicle, GPS-like positions (lon/lat with a noise
// model) and its realised route and travel time.
//
// libsumo is a process-wide singleton: one simulation at a time per process (run() loads,
// steps and closes, so calls may follow each other). Only binaries that simulate link this
// library. SUMO reports load errors on stderr only; they surface here as std::runtime_error.
#include <cstdint>
#include <string>
#include <vector>

#include "graph/geometry.hpp"  // GpsPoint

namespace routepref::sim {

struct NoiseModel {
    double sigma_m = 5;      // Gaussian position noise per axis
    double period_s = 1;     // one fix every period (a multiple of the 1 s step)
    double dropout = 0;      // probability that a fix is lost
    std::uint64_t seed = 1;  // noise stream; vehicle i's noise depends only on (seed, i)
};

struct VehiclePlan {
    std::string id;
    std::vector<std::string> edges;  // a route SUMO can drive (consecutive edges connected)
    double depart = 0;               // seconds
};

struct VehicleRecord {
    std::string id;
    std::vector<graph::GpsPoint> trace;  // noisy fixes, time order
    std::vector<std::string> driven;     // realised route: the edges of its route it reached
    double depart = -1, arrival = -1;    // -1: did not depart / arrive before the end
    bool teleported = false;             // SUMO moved it to resolve a jam: its trace jumps
    double travel_time() const { return arrival >= 0 && depart >= 0 ? arrival - depart : -1; }
};

struct SimulationOptions {
    std::string net;
    double end_s = 86400;     // stop even if vehicles remain
    std::uint64_t seed = 42;  // SUMO's own random seed
    NoiseModel noise;
    bool progress = true;  // simulated time and vehicles on stderr
};

// Runs one simulation of `plans` and returns one record per plan, in plan order.
std::vector<VehicleRecord> run(const SimulationOptions& options,
                               const std::vector<VehiclePlan>& plans);

}  // namespace routepref::sim
