// One full MaxEnt gradient evaluation, timed: N trips sampled from known weights on the
// largest strongly connected component of a network. Writes the same instance in the format
// of ../shared/bench/ref_maxent.py so that the reference can run it side by side.
// Usage: gradient_bench NET TRIPS SEED INSTANCE.json.gz [repeats]  -> JSON on stdout
#include <zlib.h>

#include <algorithm>
#include <chrono>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "graph/shortest_path.hpp"
#include "importers/sumo_net.hpp"
#include "maxent/likelihood.hpp"
#include "maxent/sampler.hpp"

using namespace routepref;

int main(int argc, char** argv) {
    if (argc < 5) {
        std::cerr << "usage: gradient_bench NET TRIPS SEED INSTANCE.json.gz [repeats]\n";
        return 2;
    }
    const std::size_t n_trips = std::stoul(argv[2]);
    const std::uint64_t seed = std::stoull(argv[3]);
    const int repeats = argc > 5 ? std::atoi(argv[5]) : 3;
    importers::Diagnostics diag;
    const auto full = importers::read_sumo_net(argv[1], {}, diag);
    const auto comp = graph::strong_components(full);
    std::vector<bool> keep(full.num_edges());
    for (std::size_t e = 0; e < keep.size(); ++e) keep[e] = comp.component[e] == 0;
    const auto g = graph::induced_subgraph(full, keep);

    const std::vector<std::string> names = {
        "travel_time",       "length",    "lanes",      "traffic_light",
        "class_residential", "turn_left", "turn_right", "turn_uturn"};
    const auto f = graph::compute_features(g, names);
    Eigen::VectorXd theta(8);
    theta << 0.1, 0.002, 0.05, 1.0, 0.8, 1.2, 0.4, 3.0;
    maxent::SampleOptions so;
    so.trips = n_trips;
    so.seed = seed;
    so.min_distance_m = 300;
    std::cerr << "sampling " << n_trips << " trips on " << g.num_edges() << " edges ...\n";
    const auto trips = maxent::sample_trips(g, f, theta, so);
    const maxent::Likelihood lik(g, f, trips);
    std::size_t total_edges = 0, longest = 0;
    for (const auto& t : trips)
        total_edges += t.edges.size(), longest = std::max(longest, t.edges.size());

    using Clock = std::chrono::steady_clock;
    auto time_it = [&](int threads, maxent::Evaluation& ev) {
        std::vector<double> s;
        for (int r = 0; r < repeats; ++r) {
            const auto t0 = Clock::now();
            ev = lik.evaluate(theta, threads);
            s.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
        }
        std::sort(s.begin(), s.end());
        return s[s.size() / 2];
    };
    maxent::Evaluation ev1, ev2;
    const double one = time_it(1, ev1), all = time_it(0, ev2);

    // the instance for ref_maxent.py (edge features of the state entered, per transition
    // the transition features), same cost weights and trips
    nlohmann::json inst;
    inst["n_states"] = g.num_edges();
    inst["edge_features"] = nlohmann::json::array();
    for (Eigen::Index e = 0; e < f.edge.rows(); ++e) {
        std::vector<double> row(f.edge.row(e).data(), f.edge.row(e).data() + f.edge.cols());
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
    for (int c : f.transition_columns) tt.push_back(theta[c]);
    inst["theta_edge"] = te;
    inst["theta_transition"] = tt;
    inst["trips"] = nlohmann::json::array();
    for (const auto& t : trips) inst["trips"].push_back(t.edges);
    const std::string text = inst.dump();
    gzFile out = gzopen(argv[4], "wb");
    gzwrite(out, text.data(), static_cast<unsigned>(text.size()));
    gzclose(out);

    std::vector<double> ge, gt;
    for (int c : f.edge_columns) ge.push_back(ev1.gradient[c]);
    for (int c : f.transition_columns) gt.push_back(ev1.gradient[c]);
    // Memory traffic of the inner loop, counted low: each block of right-hand sides streams
    // both factors once (8 B value + 4 B row index per nonzero); vectors are not counted.
    const double streamed =
        12.0 * static_cast<double>(ev1.factor_nonzeros) * static_cast<double>(ev1.solve_blocks);
    nlohmann::json r = {
        {"net", argv[1]},
        {"states", g.num_edges()},
        {"transitions", g.num_transitions()},
        {"trips", trips.size()},
        {"destinations", lik.num_destinations()},
        {"mean_trip_edges", static_cast<double>(total_edges) / trips.size()},
        {"longest_trip_edges", longest},
        {"nll", ev1.nll},
        {"grad_edge", ge},
        {"grad_transition", gt},
        {"seconds_1_thread", one},
        {"seconds_all_threads", all},
        {"same_result_any_threads", ev1.nll == ev2.nll && ev1.gradient == ev2.gradient},
        {"extended_blocks", ev1.extended_blocks},
        {"factor_nonzeros", ev1.factor_nonzeros},
        {"solve_blocks", ev1.solve_blocks},
        {"factor_gb_streamed", streamed / 1e9},
        {"effective_gb_per_s_1_thread", streamed / 1e9 / one}};
    std::cout << r.dump() << "\n";
}
