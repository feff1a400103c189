#include "pipeline/figures.hpp"

#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "baselines/learner.hpp"
#include "maxent/information.hpp"
#include "maxent/move_cost.hpp"
#include "pipeline/trip_log.hpp"
#include "plot/figures.hpp"

namespace routepref::pipeline {

using graph::EdgeIndex;
using nlohmann::json;

namespace {

std::string km(const graph::RoadGraph& g, const std::vector<EdgeIndex>& edges) {
    double m = 0;
    for (auto e : edges) m += g.length_m(e);
    std::ostringstream s;
    s.setf(std::ios::fixed);
    s.precision(1);
    s << m / 1000 << " km";
    return s.str();
}

std::string probability(double p) {
    std::ostringstream s;
    s.precision(2);
    s << "p = " << p;
    return s.str();
}

}  // namespace

std::string costs_figure(const OpenModel& m) {
    return plot::cost_map(m.network.graph, m.preference_edge_cost(), m.routes().transition_cost(),
                          "Learned costs of model '" + m.row.name + "'");
}

std::string route_figure(const OpenModel& m, const std::vector<EdgeIndex>& driven, EdgeIndex from,
                         EdgeIndex to) {
    const auto& g = m.network.graph;
    // each route's probability under the model, where its learner has a route distribution
    const bool distribution =
        baselines::route_probability(m.row.learner) == baselines::RouteProbability::path_sums;
    const auto label = [&](const std::string& what, const std::vector<EdgeIndex>& edges) {
        return what + ": " +
               (distribution ? probability(m.routes().probability(edges)) + ", " : "") +
               km(g, edges);
    };
    std::vector<plot::DrawnRoute> routes;
    if (!driven.empty())
        routes.push_back({driven, label("driven", driven), plot::series_colour(0), 6, false});
    if (const auto best = m.routes().most_likely(from, to))
        routes.push_back(
            {best->edges, label("model", best->edges), plot::series_colour(1), 3.5, false});
    const auto fastest = predict::one_feature_model(g, "travel_time");
    if (const auto quick = fastest.most_likely(from, to))
        routes.push_back(
            {quick->edges, label("fastest", quick->edges), plot::series_colour(2), 3, true});
    if (routes.empty()) throw std::runtime_error("no route between the two edges");
    return plot::route_map(g, routes,
                           "Routes from '" + g.edge_id(from) + "' to '" + g.edge_id(to) +
                               "' under model '" + m.row.name + "'");
}

std::string destination_figure(const OpenModel& m, const std::vector<EdgeIndex>& observed) {
    const predict::DestinationPredictor predictor(m.network.graph, m.path_sums(), m.prior());
    return plot::destination_map(m.network.graph, observed, predictor.posterior(observed),
                                 "Where the trip is going (model '" + m.row.name + "')");
}

std::string training_figure(const store::ModelRow& model) {
    const auto metrics = json::parse(model.metrics_json);
    if (!metrics.contains("history") || metrics["history"].empty())
        throw std::runtime_error("model '" + model.name +
                                 "' has no training history (trained before it was kept: train "
                                 "it again)");
    std::vector<plot::TrainingRun> runs;
    const auto number = [](const json& v) { return v.is_number() ? v.get<double>() : NAN; };
    for (const auto& h : metrics["history"]) {
        plot::TrainingRun r;
        r.l2 = h.at("l2").get<double>();
        for (const auto& v : h.at("loss")) r.loss.push_back(number(v));
        for (const auto& v : h.at("gradient_norm")) r.gradient_norm.push_back(number(v));
        for (const auto& v : h.at("validation_nll_per_trip")) r.validation_nll.push_back(number(v));
        runs.push_back(std::move(r));
    }
    return plot::training_chart(runs, "Training of model '" + model.name + "'");
}

std::string weights_figure(const OpenModel& m, const std::optional<Profile>& truth) {
    // the standard errors training stored; a model trained before they were kept gets them
    // from the trips it learned from, as training saw them
    const auto stored =
        nlohmann::json::parse(m.row.metrics_json).value("standard_errors", nlohmann::json::array());
    Eigen::VectorXd se(m.theta.size());
    if (stored.size() == m.row.features.size()) {
        for (std::size_t i = 0; i < stored.size(); ++i)
            se[static_cast<Eigen::Index>(i)] = stored[i].is_null()
                                                   ? std::numeric_limits<double>::quiet_NaN()
                                                   : stored[i].get<double>();
    } else {
        const auto& g = m.network.graph;
        const auto features = maxent::model_features(g, m.row.features, m.move_cost);
        const auto trips = to_demonstrations(g, m.db.trips(m.network.fingerprint, "train"));
        const maxent::Likelihood lik(g, features, trips);
        se = maxent::standard_errors(maxent::observed_information(lik, m.theta), m.row.l2);
    }
    std::vector<plot::Weight> weights;
    for (std::size_t i = 0; i < m.row.features.size(); ++i) {
        plot::Weight w;
        w.name = m.row.features[i];
        w.value = m.theta[static_cast<Eigen::Index>(i)];
        const double s = se[static_cast<Eigen::Index>(i)];
        w.lower = w.value - 1.96 * s, w.upper = w.value + 1.96 * s;
        if (truth)
            for (std::size_t j = 0; j < truth->features.size(); ++j)
                if (truth->features[j] == w.name) w.truth = truth->weights[j];
        weights.push_back(w);
    }
    return plot::weights_chart(weights, "Weights of model '" + m.row.name + "'",
                               "95 % interval (observed information)");
}

std::string eval_figure(const json& report) {
    const std::vector<std::string> metrics = {"distance match", "share >= 90 %", "exact"};
    const char* keys[] = {"distance_match", "share_90", "exact"};
    std::vector<plot::MetricGroup> methods;
    for (const auto& r : report.at("routes")) {
        plot::MetricGroup g;
        g.method = r.at("method").get<std::string>();
        for (const char* k : keys)
            g.values.push_back(r.contains(k) && r[k].is_number() ? r[k].get<double>() : NAN);
        methods.push_back(std::move(g));
    }
    std::ostringstream title;
    const auto& routes = report.at("routes");
    title << "Routes of "
          << (routes.empty() ? 0 : routes.front().value("trips", report.value("n", 0)))
          << " test trips";
    return plot::metric_bars(metrics, methods, title.str());
}

std::vector<EdgeIndex> stored_trip(const OpenModel& m, std::int64_t id) {
    for (const auto& row : m.db.trips(m.network.fingerprint))
        if (row.id == id) return to_trips(m.network.graph, {row}).front().edges;
    throw std::runtime_error("no trip " + std::to_string(id) + " on the model's network");
}

std::vector<std::string> write_model_figures(const std::string& dir, const OpenModel& m,
                                             const std::optional<Profile>& truth,
                                             const json& eval_report) {
    std::filesystem::create_directories(dir);
    std::vector<std::string> written;
    const auto put = [&](const std::string& name, const std::string& svg) {
        const auto path = (std::filesystem::path(dir) / name).string();
        write_figure(path, svg);
        written.push_back(path);
    };
    put("costs.svg", costs_figure(m));
    const auto test = m.trips("test");
    if (!test.empty()) {
        const auto& trip = test.front().edges;
        put("route.svg", route_figure(m, trip, trip.front(), trip.back()));
        const std::vector<EdgeIndex> half(
            trip.begin(),
            trip.begin() + static_cast<std::ptrdiff_t>(std::max<std::size_t>(1, trip.size() / 2)));
        put("destination.svg", destination_figure(m, half));
    }
    put("training.svg", training_figure(m.row));
    put("weights.svg", weights_figure(m, truth));
    put("eval.svg", eval_figure(eval_report));
    return written;
}

void write_figure(const std::string& path, const std::string& svg) {
    const auto ext = std::filesystem::path(path).extension().string();
    if (ext != ".svg" && ext != ".png")
        throw std::runtime_error(path + ": a figure is written as .svg or .png");
    const std::string svg_path = ext == ".svg" ? path : path + ".tmp.svg";
    {
        std::ofstream out(svg_path, std::ios::binary);
        out << svg;
        if (!out) throw std::runtime_error(svg_path + ": cannot write");
    }
    if (ext == ".svg") return;
    // rsvg-convert, without a shell: the names go as they are
    const pid_t pid = fork();
    if (pid == 0) {
        execlp("rsvg-convert", "rsvg-convert", "-b", "white", "-o", path.c_str(), svg_path.c_str(),
               static_cast<char*>(nullptr));
        _exit(127);
    }
    int status = 0;
    if (pid < 0 || waitpid(pid, &status, 0) < 0) status = -1;
    std::filesystem::remove(svg_path);
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
        throw std::runtime_error(
            path + ": rsvg-convert failed" +
            (WIFEXITED(status) && WEXITSTATUS(status) == 127
                 ? std::string(" (not installed: apt-get install librsvg2-bin)")
                 : std::string()));
}

}  // namespace routepref::pipeline
