// One full MaxEnt gradient evaluation, timed: N trips sampled from known weights on the
// largest strongly connected component of a network (SUMO or OSM), origins and destinations
// MIN..MAX metres apart (straight line). Writes the same instance in the format of
// ../shared/bench/ref_maxent.py so that the reference can run it side by side (the model's
// move cost as one more edge feature, weight = the move cost).
// Usage: gradient_bench NET TRIPS SEED INSTANCE.json.gz [repeats] [min_m] [max_m]
//   -> JSON on stdout (times are medians of `repeats`, 1 thread and all threads in turn; the
//   speed-up is the median of the rounds' ratios; INSTANCE "-" writes none)
#include <sys/resource.h>
#include <zlib.h>

#include <algorithm>
#include <chrono>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "bench/largest_component.hpp"
#include "maxent/likelihood.hpp"
#include "maxent/move_cost.hpp"
#include "maxent/path_sums.hpp"
#include "maxent/sampler.hpp"

using namespace routepref;

namespace {
double peak_rss_mb() {
    rusage ru{};
    getrusage(RUSAGE_SELF, &ru);
    return static_cast<double>(ru.ru_maxrss) / 1024.0;
}
}  // namespace

int main(int argc, char** argv) {
    if (argc < 5) {
        std::cerr << "usage: gradient_bench NET TRIPS SEED INSTANCE.json.gz [repeats] [min_m] "
                     "[max_m]\n";
        return 2;
    }
    const std::size_t n_trips = std::stoul(argv[2]);
    const std::uint64_t seed = std::stoull(argv[3]);
    const std::string instance = argv[4];
    const int repeats = argc > 5 ? std::atoi(argv[5]) : 3;
    const double min_m = argc > 6 ? std::atof(argv[6]) : 300;
    const double max_m = argc > 7 ? std::atof(argv[7]) : 0;
    const auto g = bench::largest_component(argv[1]);

    const std::vector<std::string> names = {
        "travel_time",       "length",    "lanes",      "traffic_light",
        "class_residential", "turn_left", "turn_right", "turn_uturn"};
    const double move_cost = maxent::convergent_move_cost(g);
    const auto f = maxent::model_features(g, names, move_cost);
    Eigen::VectorXd theta(8);
    theta << 0.1, 0.002, 0.05, 1.0, 0.8, 1.2, 0.4, 3.0;
    maxent::SampleOptions so;
    so.trips = n_trips;
    so.seed = seed;
    so.min_distance_m = min_m;
    so.max_distance_m = max_m;
    std::cerr << "sampling " << n_trips << " trips on " << g.num_edges() << " edges ...\n";
    const auto trips = maxent::sample_trips(g, f, theta, so);
    const maxent::Likelihood lik(g, f, trips);
    std::size_t total_edges = 0, longest = 0;
    double total_m = 0;
    for (const auto& t : trips) {
        total_edges += t.edges.size(), longest = std::max(longest, t.edges.size());
        for (auto e : t.edges) total_m += g.length_m(graph::EdgeIndex(e));
    }

    using Clock = std::chrono::steady_clock;
    auto median = [](std::vector<double> s) {
        std::sort(s.begin(), s.end());
        return s[s.size() / 2];
    };
    // the ordering and fill pattern (once per likelihood), then the numeric factorisation
    // (once per evaluation)
    std::vector<double> pattern_s, factor_s;
    std::string ordering;
    for (int r = 0; r < repeats; ++r) {
        Eigen::VectorXd ec, tc;
        graph::costs(f, theta, ec, tc);
        const auto t0 = Clock::now();
        const auto pattern = std::make_shared<const maxent::FactorPattern>(g);
        const auto t1 = Clock::now();
        ordering = pattern->ordering() == maxent::FactorPattern::Ordering::colamd
                       ? "colamd"
                       : "nested_dissection";
        const maxent::PathSums sums(pattern, ec, tc);
        pattern_s.push_back(std::chrono::duration<double>(t1 - t0).count());
        factor_s.push_back(std::chrono::duration<double>(Clock::now() - t1).count());
    }
    // 1 thread and all threads in turn, so that both see the same load on a shared machine;
    // medians, and the median of the per-round ratios
    maxent::Evaluation ev1, ev2;
    std::vector<double> s1, s2, ratio;
    for (int r = 0; r < repeats; ++r) {
        auto t0 = Clock::now();
        ev1 = lik.evaluate(theta, 1);
        s1.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
        t0 = Clock::now();
        ev2 = lik.evaluate(theta, 0);
        s2.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
        ratio.push_back(s1.back() / s2.back());
    }
    const double one = median(s1), all = median(s2), speedup = median(ratio);

    if (instance != "-") {
        // the instance for ref_maxent.py: edge features of the state entered (and a constant
        // 1 for the move cost), per transition the transition features, same weights and trips
        nlohmann::json inst;
        inst["n_states"] = g.num_edges();
        inst["edge_features"] = nlohmann::json::array();
        for (Eigen::Index e = 0; e < f.edge.rows(); ++e) {
            std::vector<double> row(f.edge.row(e).data(), f.edge.row(e).data() + f.edge.cols());
            row.push_back(1.0);
            inst["edge_features"].push_back(row);
        }
        inst["transitions"] = nlohmann::json::array();
        inst["transition_features"] = nlohmann::json::array();
        for (std::size_t t = 0; t < g.num_transitions(); ++t) {
            const graph::TransitionIndex ti(static_cast<std::uint32_t>(t));
            inst["transitions"].push_back(
                {g.transition_source(ti).value(), g.transition_target(ti).value()});
            std::vector<double> row(f.transition.row(t).data(),
                                    f.transition.row(t).data() + f.transition.cols());
            inst["transition_features"].push_back(row);
        }
        std::vector<double> te, tt;
        for (int c : f.edge_columns) te.push_back(theta[c]);
        te.push_back(move_cost);
        for (int c : f.transition_columns) tt.push_back(theta[c]);
        inst["theta_edge"] = te;
        inst["theta_transition"] = tt;
        inst["trips"] = nlohmann::json::array();
        for (const auto& t : trips) {
            nlohmann::json edges = nlohmann::json::array();
            for (auto e : t.edges) edges.push_back(e.value());
            inst["trips"].push_back(edges);
        }
        const std::string text = inst.dump();
        gzFile out = gzopen(instance.c_str(), "wb");
        gzwrite(out, text.data(), static_cast<unsigned>(text.size()));
        gzclose(out);
    }

    std::vector<double> ge, gt;
    for (int c : f.edge_columns) ge.push_back(ev1.gradient[c]);
    for (int c : f.transition_columns) gt.push_back(ev1.gradient[c]);
    nlohmann::json r = {
        {"net", argv[1]},
        {"states", g.num_edges()},
        {"transitions", g.num_transitions()},
        {"move_cost", move_cost},
        {"trips", trips.size()},
        {"destinations", lik.num_destinations()},
        {"mean_trip_edges", static_cast<double>(total_edges) / static_cast<double>(trips.size())},
        {"mean_trip_km", total_m / 1000 / static_cast<double>(trips.size())},
        {"longest_trip_edges", longest},
        {"nll", ev1.nll},
        {"grad_edge", ge},
        {"grad_transition", gt},
        {"ordering", ordering},
        {"pattern_s", median(pattern_s)},
        {"factorisation_s", median(factor_s)},
        {"seconds_1_thread", one},
        {"seconds_all_threads", all},
        {"speedup_all_threads", speedup},
        {"same_result_any_threads", ev1.nll == ev2.nll && ev1.gradient == ev2.gradient},
        {"extended_blocks", ev1.extended_blocks},
        {"solve_blocks", ev1.solve_blocks},
        {"factor_nonzeros", ev1.factor_nonzeros},
        {"factor_nonzeros_per_edge",
         static_cast<double>(ev1.factor_nonzeros) / static_cast<double>(g.num_edges())},
        {"peak_rss_mb", peak_rss_mb()}};
    std::cout << r.dump() << "\n";
}
