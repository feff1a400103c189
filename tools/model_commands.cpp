// Sub-commands around the trip log and the MaxEnt models: trips import, sample, train, model.
#include <cstdio>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>

#include "graph/features.hpp"
#include "graph/fingerprint.hpp"
#include "importers/trip_file.hpp"
#include "maxent/sampler.hpp"
#include "maxent/trainer.hpp"
#include "predict/route_model.hpp"
#include "predict/sumo_weights.hpp"
#include "store/database.hpp"
#include "tools/commands.hpp"
#include "tools/common.hpp"
#include "tools/pipeline.hpp"

namespace routepref::tools {

using graph::EdgeIndex;
using nlohmann::json;

namespace {

json model_json(const store::ModelRow& m) {
    json weights = json::object();
    for (std::size_t i = 0; i < m.features.size(); ++i) weights[m.features[i]] = m.weights[i];
    return {{"name", m.name},
            {"features", m.features},
            {"weights", weights},
            {"l2", m.l2},
            {"metrics", json::parse(m.metrics_json)},
            {"network_fingerprint", m.network_fingerprint},
            {"network_path", m.network_path},
            {"created", m.created}};
}

}  // namespace

int trips_import(const TripsImportOptions& o) {
    const graph::RoadGraph g = load_graph(o.net, o.vclass);
    store::Database db(o.db);
    // Read and check every file before writing anything: one bad file imports nothing.
    std::vector<store::TripRow> rows;
    std::size_t skipped_files = 0;
    for (const auto& file : o.files) {
        const auto trips = importers::read_trip_file(file, g);
        std::string all;
        for (const auto& t : trips) all += json(edge_ids(g, t.edges)).dump() + "\n";
        const std::string source = "file:" + file + "#" + std::to_string(content_hash(all));
        if (db.has_source(source)) {
            std::cerr << file << ": already imported, skipped\n";
            ++skipped_files;
            continue;
        }
        for (std::size_t i = 0; i < trips.size(); ++i) {
            store::TripRow r;
            r.edges = edge_ids(g, trips[i].edges);
            r.source = source;
            r.split = store::split_for(source + "#" + std::to_string(i));
            rows.push_back(std::move(r));
        }
        std::cerr << file << ": " << trips.size() << " trips\n";
    }
    const auto net_id =
        db.network(o.net, graph::fingerprint(g), g.num_edges(), g.num_transitions());
    db.add_trips(net_id, rows);
    std::cout
        << json{{"imported", rows.size()}, {"skipped_files", skipped_files}, {"db", o.db}}.dump()
        << "\n";
    return 0;
}

int sample(const SampleOptions& o) {
    const graph::RoadGraph g = load_graph(o.net, o.vclass);
    store::Database db(o.db);
    const auto s =
        sample_into(db, g, o.net, read_profile(o.profile), o.trips, o.seed, o.min_distance_m);
    std::cout << json{{"added", s.added},
                      {"source", s.source},
                      {"mean_edges_per_trip", s.mean_edges}}
                     .dump()
              << "\n";
    return 0;
}

int train(const TrainOptions& o) {
    const graph::RoadGraph g = load_graph(o.net, o.vclass);
    store::Database db(o.db);
    const auto m =
        train_into(db, g, o.net, o.model, o.features.empty() ? kDefaultFeatures : o.features, o.l2,
                   o.max_iterations, o.threads);
    std::cout << model_json(m).dump(2) << "\n";
    return 0;
}

int model(const ModelOptions& o) {
    store::Database db(o.db);
    if (o.action == "list") {
        const auto models = db.models();
        if (o.json) {
            json all = json::array();
            for (const auto& m : models) all.push_back(model_json(m));
            std::cout << all.dump(2) << "\n";
            return 0;
        }
        std::cout << std::left << std::setw(20) << "name" << std::setw(22) << "created"
                  << std::setw(18) << "status"
                  << "features\n";
        for (const auto& m : models) {
            const auto metrics = json::parse(m.metrics_json);
            std::cout << std::setw(20) << m.name << std::setw(22) << m.created << std::setw(18)
                      << metrics.value("status", std::string("?")) << m.features.size() << "\n";
        }
        return 0;
    }
    const auto m = db.model(o.name);
    if (!m) throw std::runtime_error("no model '" + o.name + "' in " + o.db);
    const json j = model_json(*m);
    if (o.action == "export" && o.format == "sumo-weights") {
        const graph::RoadGraph g = load_graph(m->network_path, "passenger");
        const UsableModel um = load_model(o.db, o.name, g, m->network_path);
        const predict::RouteModel model(g, um.features_on(g), um.theta);
        if (model.transition_cost().size() && model.transition_cost().maxCoeff() > 0)
            std::cerr
                << "warning: SUMO weights are per edge; the model's turn costs are left out\n";
        predict::write_sumo_weights(std::cout, g, model.edge_cost());
        return 0;
    }
    if (o.action == "export" || o.json) {
        std::cout << j.dump(2) << "\n";
        return 0;
    }
    std::cout << "model     " << m->name << " (" << m->created << ")\n"
              << "network   " << m->network_path << " [" << m->network_fingerprint << "]\n"
              << "l2        " << m->l2 << "\n"
              << "status    " << j["metrics"].value("status", std::string("?")) << "\n"
              << "weights\n";
    for (std::size_t i = 0; i < m->features.size(); ++i)
        std::cout << "  " << std::left << std::setw(22) << m->features[i] << std::right
                  << std::setprecision(6) << m->weights[i] << "\n";
    std::cout << "metrics   " << j["metrics"].dump() << "\n";
    return 0;
}

}  // namespace routepref::tools
