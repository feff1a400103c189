#include "sim/harness.hpp"

#include <libsumo/libsumo.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <numbers>
#include <random>
#include <stdexcept>
#include <unordered_map>

namespace routepref::sim {

namespace {

constexpr double kEarthRadiusM = 6371008.8;

// Closes the simulation however run() leaves.
struct Session {
    Session(const std::vector<std::string>& args) {
        try {
            libsumo::Simulation::load(args);
        } catch (const libsumo::TraCIException& e) {
            throw std::runtime_error("SUMO could not load the simulation (" +
                                     std::string(e.what()) + "; SUMO's message is above)");
        }
    }
    ~Session() {
        try {
            libsumo::Simulation::close();
        } catch (...) {
        }
    }
    Session(const Session&) = delete;
    Session& operator=(const Session&) = delete;
};

}  // namespace

std::vector<VehicleRecord> run(const SimulationOptions& o, const std::vector<VehiclePlan>& plans) {
    if (o.noise.period_s < 1 || std::fmod(o.noise.period_s, 1.0) != 0)
        throw std::invalid_argument("the sampling period must be a whole number of seconds");
    const Session session({"-n", o.net, "--step-length", "1", "--end", std::to_string(o.end_s),
                           "--seed", std::to_string(o.seed), "--no-step-log", "true",
                           "--no-warnings", "true", "--duration-log.disable", "true"});
    std::vector<VehicleRecord> records(plans.size());
    std::unordered_map<std::string, std::size_t> index;
    std::vector<std::mt19937_64> rng;
    for (std::size_t i = 0; i < plans.size(); ++i) {
        const auto& p = plans[i];
        records[i].id = p.id;
        index.emplace(p.id, i);
        rng.emplace_back(o.noise.seed * 0x9E3779B97F4A7C15ull + i);
        try {
            libsumo::Route::add("route_" + p.id, p.edges);
            libsumo::Vehicle::add(p.id, "route_" + p.id, "DEFAULT_VEHTYPE",
                                  std::to_string(p.depart), "best", "base", "0");
        } catch (const libsumo::TraCIException& e) {
            throw std::runtime_error("SUMO refused vehicle '" + p.id + "': " + e.what());
        }
    }
    std::vector<std::vector<std::string>> route(plans.size());  // as SUMO holds it
    std::vector<int> reached(plans.size(), -1);                 // highest route index seen
    std::normal_distribution<double> gauss(0, o.noise.sigma_m);
    std::uniform_real_distribution<double> uniform(0, 1);
    const auto period = static_cast<long>(o.noise.period_s);
    long steps = 0;
    while (libsumo::Simulation::getMinExpectedNumber() > 0 &&
           libsumo::Simulation::getTime() < o.end_s) {
        libsumo::Simulation::step();
        // getTime() is already the next step's time; SUMO's outputs label the step just done
        const double now = libsumo::Simulation::getTime() - 1.0;
        for (const auto& id : libsumo::Simulation::getDepartedIDList())
            if (auto it = index.find(id); it != index.end()) records[it->second].depart = now;
        for (const auto& id : libsumo::Simulation::getArrivedIDList())
            if (auto it = index.find(id); it != index.end()) records[it->second].arrival = now;
        for (const auto& id : libsumo::Simulation::getStartingTeleportIDList())
            if (auto it = index.find(id); it != index.end()) records[it->second].teleported = true;
        const bool fix_now = static_cast<long>(std::lround(now)) % period == 0;
        for (const auto& id : libsumo::Vehicle::getIDList()) {
            const auto it = index.find(id);
            if (it == index.end()) continue;
            VehicleRecord& r = records[it->second];
            // The route index, not the edge under the vehicle: a short edge can be crossed
            // between two steps.
            if (route[it->second].empty()) route[it->second] = libsumo::Vehicle::getRoute(id);
            reached[it->second] =
                std::max(reached[it->second], libsumo::Vehicle::getRouteIndex(id));
            if (!fix_now) continue;
            auto& g = rng[it->second];
            const double ex = gauss(g), ey = gauss(g);  // drawn always: noise per vehicle is fixed
            if (o.noise.dropout > 0 && uniform(g) < o.noise.dropout) continue;
            const auto xy = libsumo::Vehicle::getPosition(id);
            const auto geo = libsumo::Simulation::convertGeo(xy.x, xy.y);
            const double lat = geo.y + ey / kEarthRadiusM * 180 / std::numbers::pi;
            const double lon =
                geo.x + ex / (kEarthRadiusM * std::cos(geo.y * std::numbers::pi / 180)) * 180 /
                            std::numbers::pi;
            r.trace.push_back({lon, lat, now});
        }
        if (o.progress && ++steps % 600 == 0)
            std::cerr << "simulated " << now << " s, " << libsumo::Vehicle::getIDCount()
                      << " vehicles running, " << libsumo::Simulation::getArrivedNumber()
                      << " arrived this step\n";
    }
    for (std::size_t i = 0; i < records.size(); ++i) {
        const auto& r = route[i];
        const auto last = records[i].arrival >= 0 ? static_cast<int>(r.size()) - 1 : reached[i];
        records[i].driven.assign(r.begin(), r.begin() + std::max(0, last + 1));
    }
    return records;
}

}  // namespace routepref::sim
