#include "tools/cli.hpp"

#include <malloc.h>
#include <sys/auxv.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <stdexcept>

#include "baselines/learner.hpp"
#include "graph/shortest_path.hpp"

namespace routepref::tools {

using nlohmann::json;

void add_db_option(CLI::App* c, std::string& db, const std::string& help) {
    c->add_option("--db", db, help)->capture_default_str();
}

void add_network_options(CLI::App* c, NetworkArgs& a, bool required, const std::string& help) {
    auto* net = c->add_option("--net", a.net, help)->check(CLI::ExistingFile);
    if (required) net->required();
    c->add_option("--vclass", a.vclass, "vehicle class whose edges are kept")
        ->capture_default_str();
}

void add_report_options(CLI::App* c, ReportArgs& a) {
    c->add_flag("--json", a.json, "the report as JSON instead of the table");
    c->add_option("--out", a.out, "also write the JSON report to this file");
}

bool emit_json(const ReportArgs& a, const json& report) {
    if (!a.out.empty()) write_file(a.out, report.dump(2) + "\n");
    if (a.json) std::cout << report.dump(2) << "\n";
    return a.json;
}

void print_share(const std::optional<double>& share, int width) {
    if (share)
        std::cout << std::setw(width) << *share;
    else
        std::cout << std::setw(width) << "-";
}

void tune_malloc(char** argv) {
    const char* tunables = std::getenv("GLIBC_TUNABLES");
    // (a set-user-ID start would drop GLIBC_TUNABLES, and this would start again for ever)
    if (getauxval(AT_SECURE) == 0 &&
        (tunables == nullptr || std::strstr(tunables, "glibc.malloc.hugetlb") == nullptr)) {
        const std::string with =
            (tunables && *tunables ? std::string(tunables) + ":" : "") + "glibc.malloc.hugetlb=1";
        setenv("GLIBC_TUNABLES", with.c_str(), 1);
        execv("/proc/self/exe", argv);  // returns only where it cannot: then on without
    }
    // no allocation from mmap (whose chunks are unmapped when freed), and no trimming of the
    // heap's top
    mallopt(M_MMAP_MAX, 0);
    mallopt(M_TRIM_THRESHOLD, std::numeric_limits<int>::max());
}

void write_file(const std::string& path, const std::string& text) {
    std::ofstream out(path);
    out << text;
    if (!out) throw std::runtime_error(path + ": cannot write");
}

Endpoint resolve_endpoint(const graph::RoadGraph& g, const std::string& text,
                          const std::string& option) {
    if (auto e = g.find_edge(text)) return {*e, 0};
    {
        if (const auto at = graph::parse_lonlat(text)) {
            auto snap = graph::nearest_edge(g, *at);
            if (!snap)
                throw std::runtime_error(option + " " + text +
                                         ": the network is not geo-referenced; give an edge id");
            std::cerr << option << " " << text << " snapped to edge '" << g.edge_id(snap->edge)
                      << "' at " << snap->distance_m << " m\n";
            return {snap->edge, snap->distance_m};
        }
    }
    throw std::runtime_error(option + " '" + text + "' is neither an edge id nor LON,LAT");
}

nlohmann::json model_json(const store::ModelRow& m) {
    nlohmann::json weights = nlohmann::json::object();
    for (std::size_t i = 0; i < m.features.size(); ++i) weights[m.features[i]] = m.weights[i];
    return {{"name", m.name},
            {"learner", m.learner},
            {"features", m.features},
            {"weights", weights},
            {"l2", m.l2},
            {"metrics", nlohmann::json::parse(m.metrics_json)},
            {"network_fingerprint", m.network_fingerprint},
            {"network_path", m.network_path},
            {"vclass", m.vclass},
            {"created", m.created}};
}

void add_train_options(CLI::App* c, TrainArgs& a) {
    add_network_options(c, a.network, true);
    auto& s = a.settings;
    c->add_option("--model", s.model, "name to store the model under")->required();
    c->add_option("--learner", s.learner, "maxent, or a baseline (docs/learners.md)")
        ->check(CLI::IsMember(baselines::learner_names()))
        ->capture_default_str();
    c->add_option("--features", s.features, "comma-separated feature names")->delimiter(',');
    c->add_option("--l2", s.l2, "L2 weight (default: chosen on the validation split)");
    c->add_option("--max-iterations", s.max_iterations, "L-BFGS-B iterations")
        ->capture_default_str();
    c->add_option("--threads", s.threads, "threads (0: all cores)")->capture_default_str();
    c->add_flag("--validation-history", s.validation_history,
                "the validation NLL after every iteration too (for plot training; one more "
                "factorisation per iteration)");
    c->add_option("--checkpoint", s.checkpoint,
                  "keep the run's state in this file after every iteration; resume from it");
    add_db_option(c, a.db);
}

std::vector<graph::EdgeIndex> edges_option(const graph::RoadGraph& g,
                                           const std::vector<std::string>& ids) {
    std::vector<graph::EdgeIndex> edges;
    for (const auto& id : ids) {
        const auto e = g.find_edge(id);
        if (!e) throw std::runtime_error("--edges: unknown edge '" + id + "'");
        edges.push_back(*e);
    }
    return edges;
}

}  // namespace routepref::tools
