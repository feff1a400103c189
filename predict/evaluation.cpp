#include "predict/evaluation.hpp"

#include <cmath>
#include <unordered_set>

namespace routepref::predict {

using graph::EdgeIndex;

RoutePredictor most_likely_routes(const RouteModel& model) {
    return [&model](graph::EdgeIndex a, graph::EdgeIndex b) { return model.most_likely(a, b); };
}

double distance_match(const graph::RoadGraph& g, const std::vector<EdgeIndex>& truth,
                      const std::vector<EdgeIndex>& predicted) {
    std::unordered_set<EdgeIndex> used(predicted.begin(), predicted.end());
    double total = 0, matched = 0;
    for (auto e : truth) {
        total += g.length_m(e);
        if (used.count(e)) matched += g.length_m(e);
    }
    return total > 0 ? matched / total : 1.0;
}

RouteMetrics evaluate_routes(const graph::RoadGraph& g, const std::string& method,
                             const RoutePredictor& predict, const std::vector<maxent::Trip>& test,
                             const RouteModel* model_for_nll) {
    RouteMetrics m;
    m.method = method;
    double nll = 0;
    for (const auto& trip : test) {
        if (trip.edges.size() < 2) continue;
        const auto& truth = trip.edges;
        const auto p = predict(truth.front(), truth.back());
        const double match = p ? distance_match(g, truth, p->edges) : 0.0;
        m.distance_match += match;
        m.share_90 += match >= 0.9;
        m.exact += p && p->edges == truth;
        if (model_for_nll)
            nll += model_for_nll->cost(truth) +
                   model_for_nll->log_partition(truth.front(), truth.back());
        ++m.trips;
    }
    if (m.trips) {
        const double n = static_cast<double>(m.trips);
        m.distance_match /= n, m.share_90 /= n, m.exact /= n;
        if (model_for_nll) m.nll_per_trip = nll / n;
    }
    return m;
}

std::vector<EdgeIndex> observed_prefix(const graph::RoadGraph& g, const maxent::Trip& trip,
                                       double fraction) {
    double total = 0;
    for (auto e : trip.edges) total += g.length_m(e);
    std::vector<EdgeIndex> prefix;
    double covered = 0;
    for (std::size_t i = 0; i + 1 < trip.edges.size(); ++i) {
        prefix.push_back(trip.edges[i]);
        covered += g.length_m(trip.edges[i]);
        if (covered >= fraction * total) break;
    }
    return prefix;
}

std::vector<DestinationMetrics> evaluate_destinations(const graph::RoadGraph& g,
                                                      const DestinationPredictor& predictor,
                                                      const DestinationPrior& prior,
                                                      const std::vector<maxent::Trip>& test,
                                                      const std::vector<double>& fractions) {
    std::vector<DestinationMetrics> out;
    std::vector<double> prior_p(prior.log_prior.size());
    for (std::size_t e = 0; e < prior_p.size(); ++e) prior_p[e] = std::exp(prior.log_prior[e]);
    const auto prior_top = DestinationPredictor::top_k(prior_p, 5);
    const auto prior_centroid = predictor.centroid_xy(prior_p);
    for (double f : fractions) {
        DestinationMetrics model{"model", f, 0.0, 0.0}, base{"prior", f, 0.0, 0.0};
        DestinationMetrics here{"here", f, std::nullopt, std::nullopt};
        for (const auto& trip : test) {
            if (trip.edges.size() < 2) continue;
            const EdgeIndex truth = trip.edges.back();
            const auto truth_xy = predictor.midpoint_xy(truth);
            const auto prefix = observed_prefix(g, trip, f);
            const auto p = predictor.posterior(prefix);
            const auto top = DestinationPredictor::top_k(p, 5);
            auto error = [&](DestinationMetrics& m, graph::XY at) {
                m.mean_error_m += std::hypot(at.x - truth_xy.x, at.y - truth_xy.y);
                ++m.trips;
            };
            auto score = [&](DestinationMetrics& m, const auto& ranked, graph::XY centroid) {
                *m.top1 += !ranked.empty() && ranked[0].first == truth;
                for (const auto& [e, prob] : ranked) *m.top5 += e == truth;
                error(m, centroid);
            };
            score(model, top, predictor.centroid_xy(p));
            score(base, prior_top, prior_centroid);
            error(here, predictor.midpoint_xy(prefix.back()));
        }
        for (auto* m : {&model, &base, &here})
            if (m->trips) {
                const double n = static_cast<double>(m->trips);
                if (m->top1) *m->top1 /= n, *m->top5 /= n;
                m->mean_error_m /= n;
            }
        out.push_back(model);
        out.push_back(base);
        out.push_back(here);
    }
    return out;
}

std::vector<NextEdgeMetrics> evaluate_next_edges(const graph::RoadGraph& g, const RouteModel& model,
                                                 const RouteModel& fastest,
                                                 const std::vector<maxent::Trip>& test) {
    NextEdgeMetrics learned{"model"}, quickest{"fastest"};
    const auto first_out = g.first_out();
    for (const auto& trip : test) {
        const auto& route = trip.edges;
        if (route.size() < 2) continue;
        const auto next = model.most_probable_next_edges(route);
        bool any = false;
        for (std::size_t i = 0; i + 1 < route.size(); ++i) {
            const auto at = route[i].value();
            if (first_out[at + 1] - first_out[at] < 2) continue;  // no choice here
            any = true;
            ++learned.choices, ++quickest.choices;
            learned.accuracy += next[i] == route[i + 1];
            const auto path = fastest.most_likely(route[i], route.back());
            quickest.accuracy += path && path->edges.size() > 1 && path->edges[1] == route[i + 1];
        }
        learned.trips += any, quickest.trips += any;
    }
    for (auto* m : {&learned, &quickest})
        if (m->choices) m->accuracy /= static_cast<double>(m->choices);
    return {learned, quickest};
}

nlohmann::json to_json(const RouteMetrics& m) {
    return {{"method", m.method},
            {"distance_match", m.distance_match},
            {"share_90", m.share_90},
            {"exact", m.exact},
            {"nll_per_trip", m.nll_per_trip ? nlohmann::json(*m.nll_per_trip) : nullptr},
            {"trips", m.trips}};
}

nlohmann::json to_json(const DestinationMetrics& m) {
    return {{"method", m.method},
            {"fraction", m.fraction},
            {"top1", m.top1 ? nlohmann::json(*m.top1) : nullptr},
            {"top5", m.top5 ? nlohmann::json(*m.top5) : nullptr},
            {"mean_error_m", m.mean_error_m},
            {"trips", m.trips}};
}

nlohmann::json to_json(const NextEdgeMetrics& m) {
    return {
        {"method", m.method}, {"accuracy", m.accuracy}, {"choices", m.choices}, {"trips", m.trips}};
}

}  // namespace routepref::predict
