// The SUMO harness against SUMO's own output: the same routes run through the `sumo` binary
// with geo FCD and tripinfo give the positions and arrival times the harness must record.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <pugixml.hpp>

#include "sim/harness.hpp"

namespace routepref::sim {
namespace {

const std::string kDrt = "/usr/share/sumo/tools/game/DRT/osm.net.xml";

// Three DRT routes taken from SUMO's duarouter output of the DRT game (driveable as given).
const std::vector<VehiclePlan> kPlans = {
    {"a",
     {"314415495#4", "314415495#5", "314415495#6", "314415495#7", "314415495#8", "314415495#9",
      "314415495#10", "314415495#11", "314415495#12", "314415495#13"},
     0},
    {"b", {"190083618#0", "-190083618#2", "-24214694#5", "-24214694#4"}, 3},
    {"c", {"-26991766#9", "-26991766#8", "-26991766#7", "-142575704#7", "-142575704#5"}, 5}};

double metres(const graph::GpsPoint& a, const graph::GpsPoint& b) {
    const double k = 6371008.8 * M_PI / 180;
    return std::hypot((a.lon - b.lon) * k * std::cos(a.lat * M_PI / 180), (a.lat - b.lat) * k);
}

struct SumoRun {
    std::map<std::string, std::map<long, graph::GpsPoint>> fcd;  // vehicle -> time -> position
    std::map<std::string, double> depart, arrival;
};

SumoRun run_sumo_binary(const std::vector<VehiclePlan>& plans) {
    const auto dir = std::filesystem::temp_directory_path() / "routepref_sim_harness";
    std::filesystem::create_directories(dir);
    {
        std::ofstream r(dir / "routes.rou.xml");
        r << "<routes>\n";
        for (const auto& p : plans) {
            r << "  <vehicle id=\"" << p.id << "\" depart=\"" << p.depart
              << "\" departLane=\"best\" departPos=\"base\" departSpeed=\"0\"><route edges=\"";
            for (std::size_t i = 0; i < p.edges.size(); ++i) r << (i ? " " : "") << p.edges[i];
            r << "\"/></vehicle>\n";
        }
        r << "</routes>\n";
    }
    const std::string cmd = "cd " + dir.string() + " && SUMO_HOME=/usr/share/sumo sumo -n " + kDrt +
                            " -r routes.rou.xml --step-length 1 --seed 42 --fcd-output fcd.xml "
                            "--fcd-output.geo true --tripinfo-output tripinfo.xml "
                            "--no-step-log --no-warnings > sumo.log 2>&1";
    EXPECT_EQ(std::system(cmd.c_str()), 0);
    SumoRun out;
    pugi::xml_document fcd, trips;
    EXPECT_TRUE(fcd.load_file((dir / "fcd.xml").c_str()));
    for (auto step : fcd.child("fcd-export").children("timestep"))
        for (auto v : step.children("vehicle"))
            out.fcd[v.attribute("id").value()][std::lround(step.attribute("time").as_double())] = {
                v.attribute("x").as_double(), v.attribute("y").as_double(),
                step.attribute("time").as_double()};
    EXPECT_TRUE(trips.load_file((dir / "tripinfo.xml").c_str()));
    for (auto t : trips.child("tripinfos").children("tripinfo")) {
        out.depart[t.attribute("id").value()] = t.attribute("depart").as_double();
        out.arrival[t.attribute("id").value()] = t.attribute("arrival").as_double();
    }
    return out;
}

TEST(SimHarness, NoiseFreeTracesAndTimesEqualSumosOwnOutput) {
    ASSERT_TRUE(std::filesystem::exists(kDrt)) << "run scripts/setup.sh";
    SimulationOptions o;
    o.net = kDrt;
    o.noise.sigma_m = 0;
    o.progress = false;
    const auto records = run(o, kPlans);
    const auto sumo = run_sumo_binary(kPlans);
    ASSERT_EQ(records.size(), kPlans.size());
    for (std::size_t i = 0; i < records.size(); ++i) {
        const auto& r = records[i];
        EXPECT_EQ(r.id, kPlans[i].id);
        EXPECT_EQ(r.driven, kPlans[i].edges) << r.id;  // realised route = planned route
        EXPECT_FALSE(r.teleported);
        EXPECT_DOUBLE_EQ(r.depart, sumo.depart.at(r.id));
        EXPECT_DOUBLE_EQ(r.arrival, sumo.arrival.at(r.id));
        const auto& expected = sumo.fcd.at(r.id);
        // SUMO writes FCD after each step; the harness records after each step too
        ASSERT_EQ(r.trace.size(), expected.size()) << r.id;
        for (const auto& fix : r.trace) {
            const auto it = expected.find(std::lround(fix.t));
            ASSERT_NE(it, expected.end()) << r.id << " at " << fix.t;
            // FCD rounds to 1e-6 degrees: up to 0.07 m here
            EXPECT_LT(metres(fix, it->second), 0.1) << r.id << " at " << fix.t;
        }
    }
}

TEST(SimHarness, NoiseModelSigmaPeriodAndDropouts) {
    std::vector<VehiclePlan> plans;  // ten of each, 20 s apart: over 300 fixes kept
    for (int k = 0; k < 10; ++k)
        for (auto p : kPlans) {
            p.id += std::to_string(k);
            p.depart += 20 * k;
            plans.push_back(p);
        }
    SimulationOptions clean;
    clean.net = kDrt;
    clean.noise.sigma_m = 0;
    clean.progress = false;
    const auto truth = run(clean, plans);
    SimulationOptions noisy = clean;
    noisy.noise = {.sigma_m = 5, .period_s = 2, .dropout = 0.25, .seed = 9};
    const auto records = run(noisy, plans);
    double sum2 = 0;
    std::size_t n = 0, possible = 0;
    for (std::size_t i = 0; i < records.size(); ++i) {
        std::map<long, graph::GpsPoint> at;
        for (const auto& f : truth[i].trace) at[std::lround(f.t)] = f;
        for (const auto& [t, f] : at) possible += t % 2 == 0;
        for (const auto& f : records[i].trace) {
            EXPECT_EQ(std::lround(f.t) % 2, 0) << "a fix off the 2 s period";
            const double d = metres(f, at.at(std::lround(f.t)));
            sum2 += d * d, ++n;
        }
        EXPECT_EQ(records[i].driven, truth[i].driven);  // noise does not change the driving
    }
    ASSERT_GT(n, 300u);
    // the 2-D error of N(0, 5^2) per axis has mean square 2 * 25
    EXPECT_NEAR(std::sqrt(sum2 / static_cast<double>(n) / 2), 5.0, 0.5);
    EXPECT_NEAR(static_cast<double>(n) / static_cast<double>(possible), 0.75, 0.07);
    // the same seed gives the same traces
    const auto again = run(noisy, plans);
    EXPECT_EQ(again[1].trace.size(), records[1].trace.size());
    EXPECT_EQ(again[1].trace.back().lon, records[1].trace.back().lon);
}

TEST(SimHarness, ABadNetworkIsAnErrorNotACrash) {
    SimulationOptions o;
    o.net = "/nonexistent.net.xml";
    o.progress = false;
    EXPECT_THROW(run(o, {}), std::runtime_error);
}

}  // namespace
}  // namespace routepref::sim
