// routepref train: learn feature weights from the stored trips (MaxEnt IRL). routepref model:
// list, show or export the trained models.
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "baselines/learner.hpp"
#include "pipeline/model.hpp"
#include "pipeline/network.hpp"
#include "pipeline/steps.hpp"
#include "predict/sumo_weights.hpp"
#include "store/database.hpp"
#include "tools/cli.hpp"

namespace routepref::tools {

using nlohmann::json;

namespace {

int train(const TrainArgs& o) {
    const auto net = pipeline::load_network(o.network.net, o.network.vclass);
    store::Database db(o.db);
    std::cout << model_json(pipeline::train_into(db, net, o.settings).model).dump(2) << "\n";
    return 0;
}

struct ModelArgs {
    std::string db = "routepref.db";
    std::string action;  // list | show | export
    std::string name;
    bool json = false;
    std::string format = "json";
};

int list_models(const store::Database& db, bool as_json) {
    const auto models = db.models();
    if (as_json) {
        json all = json::array();
        for (const auto& m : models) all.push_back(model_json(m));
        std::cout << all.dump(2) << "\n";
        return 0;
    }
    std::cout << std::left << std::setw(20) << "name" << std::setw(22) << "created" << std::setw(18)
              << "status"
              << "features\n";
    for (const auto& m : models) {
        const auto metrics = json::parse(m.metrics_json);
        std::cout << std::setw(20) << m.name << std::setw(22) << m.created << std::setw(18)
                  << metrics.value("status", std::string("?")) << m.features.size() << "\n";
    }
    return 0;
}

int export_sumo_weights(const ModelArgs& o) {
    const pipeline::OpenModel m(o.db, o.name);
    if (m.routes().transition_cost().size() && m.routes().transition_cost().maxCoeff() > 0)
        std::cerr << "warning: SUMO weights are per edge; the model's turn costs are left out\n";
    predict::write_sumo_weights(std::cout, m.network.graph, m.routes().edge_cost());
    return 0;
}

int model(const ModelArgs& o) {
    if (o.action == "export" && o.format == "sumo-weights") return export_sumo_weights(o);
    store::Database db(o.db);
    if (o.action == "list") return list_models(db, o.json);
    const auto m = db.model(o.name);
    if (!m) throw std::runtime_error("no model '" + o.name + "' in " + o.db);
    json j = model_json(*m);
    if (o.action == "export" || o.json) {
        if (o.action == "export") j["parameters"] = json::parse(m->parameters_json);
        std::cout << j.dump(2) << "\n";
        return 0;
    }
    std::cout << "model     " << m->name << " (" << m->created << ")\n"
              << "network   " << m->network_path << " [" << m->network_fingerprint << "], vClass "
              << m->vclass << "\n"
              << "learner   " << m->learner << "\n"
              << "l2        " << m->l2 << "\n"
              << "status    " << j["metrics"].value("status", std::string("?")) << "\n";
    if (!baselines::has_weights(m->learner)) {
        std::cout << "weights   none: " << m->learner
                  << "'s model is its parameters (routepref model export " << m->name << ")\n"
                  << "metrics   " << j["metrics"].dump() << "\n";
        return 0;
    }
    std::cout << "weights   (standard errors and 95 % intervals from the observed information)\n"
              << "  " << std::left << std::setw(22) << "feature" << std::right << std::setw(12)
              << "weight" << std::setw(12) << "std. error"
              << "   95 % interval\n";
    // models trained before standard errors were kept have none
    const auto errors = j["metrics"].value("standard_errors", json::array());
    for (std::size_t i = 0; i < m->features.size(); ++i) {
        const double w = m->weights[i];
        std::cout << "  " << std::left << std::setw(22) << m->features[i] << std::right
                  << std::setprecision(6) << std::setw(12) << w;
        if (i >= errors.size()) {
            std::cout << std::setw(12) << "-"
                      << "\n";
            continue;
        }
        if (errors[i].is_null()) {
            std::cout << std::setw(12) << "-"
                      << "   not identified by the trips\n";
            continue;
        }
        const double se = errors[i].get<double>();
        // weights are bounded below by 0, and so is the interval
        std::ostringstream interval;
        interval << std::setprecision(4) << "[" << std::max(0.0, w - 1.96 * se) << ", "
                 << w + 1.96 * se << "]";
        const char* flag = w == 0          ? "at the bound 0"
                           : 1.96 * se > w ? "barely identified: the interval reaches 0"
                                           : "";
        std::cout << std::setw(12) << std::setprecision(4) << se << "   ";
        if (*flag)
            std::cout << std::left << std::setw(22) << interval.str() << std::right << " " << flag;
        else
            std::cout << interval.str();
        std::cout << "\n";
    }
    std::cout << "metrics   " << j["metrics"].dump() << "\n";
    return 0;
}

}  // namespace

void add_model_commands(CLI::App& app, Runner& run) {
    auto tr = std::make_shared<TrainArgs>();
    auto* c = app.add_subcommand(
        "train", "Learn feature weights from the stored trips (MaxEnt IRL or a baseline learner)");
    add_train_options(c, *tr);
    on_parsed(c, run, tr, train);

    auto mo = std::make_shared<ModelArgs>();
    auto* mod = app.add_subcommand("model", "List, show or export trained models");
    mod->add_option("action", mo->action, "list | show | export")
        ->required()
        ->check(CLI::IsMember({"list", "show", "export"}));
    mod->add_option("name", mo->name, "model name (show, export)");
    mod->add_flag("--json", mo->json, "machine-readable output");
    mod->add_option("--format", mo->format, "export format")
        ->check(CLI::IsMember({"json", "sumo-weights"}))
        ->capture_default_str();
    add_db_option(mod, mo->db);
    mod->callback([&run, mo] {
        if (mo->action != "list" && mo->name.empty())
            throw CLI::ValidationError("model " + mo->action + " needs NAME");
        run = [mo] { return model(*mo); };
    });
}

}  // namespace routepref::tools
