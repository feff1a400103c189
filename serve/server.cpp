#include "serve/server.hpp"

#include <algorithm>
#include <chrono>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "baselines/learner.hpp"
#include "graph/features.hpp"
#include "graph/shortest_path.hpp"
#include "importers/diagnostics.hpp"
#include "matching/map_matcher.hpp"
#include "pipeline/answers.hpp"
#include "pipeline/model.hpp"
#include "plot/figures.hpp"
#include "predict/destination.hpp"
#include "serve/map_page.hpp"
#include "serve/query.hpp"

// Last: it brings <resolv.h>, whose `_res` macro breaks Eigen headers included after it.
#include <httplib.h>

namespace routepref::serve {

using graph::EdgeIndex;
using nlohmann::json;

namespace {

// One served model with everything its questions need, built once.
struct Served {
    std::unique_ptr<pipeline::OpenModel> model;
    std::unique_ptr<predict::DestinationPredictor> destinations;
    std::unique_ptr<matching::MapMatcher> matcher;  // null on a network without lon/lat
    std::unique_ptr<graph::EdgeLocator> locator;    // snaps as graph::nearest_edge does
    std::string network_geojson;                    // for the map page, made once
};

// The network as GeoJSON lines, each with its edge id and its colour on the cost map
// (plot::cost_colours of OpenModel::preference_edge_cost).
std::string network_geojson(const pipeline::OpenModel& m) {
    const auto& g = m.network.graph;
    const auto colours = plot::cost_colours(g, m.preference_edge_cost());
    json features = json::array();
    for (std::uint32_t e = 0; e < g.num_edges(); ++e) {
        json coords = json::array();
        if (g.geo_referenced())
            for (auto p : g.shape_lonlat(EdgeIndex(e))) coords.push_back({p.lon, p.lat});
        features.push_back(
            {{"type", "Feature"},
             {"geometry", {{"type", "LineString"}, {"coordinates", coords}}},
             {"properties", {{"edge", g.edge_id(EdgeIndex(e))}, {"colour", colours[e].hex()}}}});
    }
    return json{{"type", "FeatureCollection"}, {"features", features}}.dump();
}

std::string read_text(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream out;
    out << in.rdbuf();
    return in ? out.str() : std::string();
}

}  // namespace

struct Server::State {
    ServeSettings settings;
    std::map<std::string, Served> models;
    const Served* first = nullptr;  // its network hosts the baselines and /nearest
    std::unique_ptr<predict::RouteModel> fastest, shortest;
    std::map<std::string, std::string> leaflet;  // file name -> content; empty: not installed
    httplib::Server http;
    int port = 0;
    std::mutex log_mutex;
    // requests inside a handler, and when the last one began (steady clock, ns)
    mutable std::atomic<int> in_flight{0};
    mutable std::atomic<std::int64_t> last_start_ns{0};

    QueryLimits limits() const { return {settings.max_alternatives, settings.max_points}; }
    const Served& served(const std::string& name) const {
        const auto it = models.find(name);
        if (it == models.end()) refuse(404, "NotFound", "no model '" + name + "' is served");
        return it->second;
    }
    pipeline::Endpoint snap(const Served& s, const graph::GpsPoint& p) const {
        if (!s.model->network.graph.geo_referenced())
            refuse(400, "NoSegment", "the network is not geo-referenced");
        const auto at = s.locator->nearest(p.position(), settings.max_snap_m);
        if (!at)
            refuse(400, "NoSegment",
                   "no road within " + std::to_string(settings.max_snap_m) + " m of " +
                       std::to_string(p.lon) + "," + std::to_string(p.lat));
        return {at->edge, at->distance_m};
    }

    json route(const std::string& name, const std::string& coordinates,
               const httplib::Request& req) const {
        const auto q = parse_route_query(name, coordinates, req.params, limits());
        const auto& s = q.baseline ? *first : served(name);
        const auto& g = s.model->network.graph;
        const auto from = snap(s, q.from), to = snap(s, q.to);
        const auto answer =
            q.baseline ? pipeline::route_answer(g, name == "fastest" ? *fastest : *shortest, from,
                                                to, 1, false, name == "fastest" ? "time" : "length")
                       : pipeline::route_answer(g, s.model->routes(), from, to, q.alternatives,
                                                true, "model:" + name);
        if (!answer)
            refuse(400, "NoRoute",
                   "no route from '" + g.edge_id(from.edge) + "' to '" + g.edge_id(to.edge) + "'");
        return *answer;
    }

    json destination(const std::string& name, const std::string& coordinates,
                     const httplib::Request& req) const {
        const auto& s = served(name);
        const auto& g = s.model->network.graph;
        const auto q = parse_destination_query(coordinates, req.params, limits());
        std::vector<EdgeIndex> observed;
        for (const auto& id : q.edge_ids) {
            const auto e = g.find_edge(id);
            if (!e) refuse(400, "InvalidQuery", "unknown edge '" + id.substr(0, 64) + "'");
            observed.push_back(*e);
        }
        if (!q.fixes.empty()) {
            if (!s.matcher)
                refuse(400, "InvalidQuery", "the network is not geo-referenced; give ?edges=");
            try {
                observed = pipeline::observed_from_fixes(*s.matcher, q.fixes);
            } catch (const std::invalid_argument& e) {
                refuse(400, "NoSegment", e.what());
            }
        }
        return pipeline::destination_answer(g, *s.destinations, observed, q.k, q.cell_m);
    }

    json nearest(const std::string& coordinates, const httplib::Request& req) const {
        const auto& s = req.has_param("model") ? served(req.get_param_value("model")) : *first;
        const auto point = parse_nearest_query(coordinates);
        const auto& g = s.model->network.graph;
        const auto at = snap(s, point);
        const auto shape = g.shape_lonlat(at.edge);
        return {{"waypoints",
                 {{{"edge", g.edge_id(at.edge)},
                   {"name", g.name(at.edge)},
                   {"distance_m", at.snap_m},
                   {"edge_start", {shape.front().lon, shape.front().lat}},
                   {"edge_end", {shape.back().lon, shape.back().lat}}}}}};
    }

    json list_models() const {
        json out = json::array();
        for (const auto& [name, s] : models) {
            const auto& row = s.model->row;
            json weights = json::object();
            for (std::size_t i = 0; i < row.features.size(); ++i)
                weights[row.features[i]] = row.weights[i];
            out.push_back({{"name", name},
                           {"features", row.features},
                           {"weights", weights},
                           {"l2", row.l2},
                           {"vclass", row.vclass},
                           {"network", s.model->network.path},
                           {"network_fingerprint", row.network_fingerprint},
                           {"metrics", json::parse(row.metrics_json, nullptr, false)}});
        }
        return {{"models", out}};
    }

    // Runs one handler: its answer with "code": "Ok", or its refusal as JSON.
    template <class F>
    void reply(httplib::Response& res, F&& answer) const {
        ++in_flight;
        last_start_ns = std::chrono::steady_clock::now().time_since_epoch().count();
        struct Done {
            std::atomic<int>& n;
            ~Done() { --n; }
        } done{in_flight};
        json body;
        try {
            body = answer();
            body["code"] = "Ok";
            res.status = 200;
        } catch (const Refusal& r) {
            body = {{"code", r.code}, {"message", r.message}};
            res.status = r.status;
        }
        res.set_content(body.dump(), "application/json");
    }
};

Server::Server(const ServeSettings& settings) : m_state(std::make_unique<State>()) {
    auto& st = *m_state;
    st.settings = settings;
    if (settings.models.empty()) throw std::invalid_argument("serve needs at least one model");
    for (const auto& name : settings.models) {
        if (name == "fastest" || name == "shortest")
            throw std::invalid_argument("'" + name + "' is a baseline's name; rename the model");
        if (st.models.count(name)) continue;
        std::cerr << "loading model '" << name << "' ...\n";
        Served s;
        s.model = std::make_unique<pipeline::OpenModel>(settings.db, name, settings.net);
        // every answer carries probabilities: the model needs a distribution over routes
        if (baselines::route_probability(s.model->row.learner) !=
            baselines::RouteProbability::path_sums)
            throw std::invalid_argument("model '" + name + "' (" + s.model->row.learner +
                                        ") has no distribution over routes to serve; serve "
                                        "answers for maxent, birl and markov models");
        const auto& g = s.model->network.graph;
        // made now, not on the first request: the factorisation, the landmarks, the indexes
        s.model->routes().landmarks();
        s.destinations = std::make_unique<predict::DestinationPredictor>(g, s.model->path_sums(),
                                                                         s.model->prior());
        if (g.geo_referenced()) s.matcher = std::make_unique<matching::MapMatcher>(g);
        s.locator = std::make_unique<graph::EdgeLocator>(g);
        s.network_geojson = network_geojson(*s.model);
        st.models.emplace(name, std::move(s));
    }
    st.first = &st.models.at(settings.models.front());
    const auto& g = st.first->model->network.graph;
    // new from the prvalue: RouteModel is neither copied nor moved
    st.fastest.reset(new predict::RouteModel(predict::one_feature_model(g, "travel_time")));
    st.shortest.reset(new predict::RouteModel(predict::one_feature_model(g, "length")));
    st.fastest->landmarks(), st.shortest->landmarks();
    for (const char* file : {"leaflet.js", "leaflet.css"})
        if (auto text = read_text(settings.leaflet_dir + "/" + file); !text.empty())
            st.leaflet[file] = std::move(text);
    if (st.leaflet.size() < 2)
        std::cerr << "warning: no Leaflet in " << settings.leaflet_dir
                  << " (apt-get install libjs-leaflet): the map page at / cannot draw\n";

    auto& http = st.http;
    const int threads =
        settings.threads > 0
            ? settings.threads
            : std::max(8, 2 * static_cast<int>(std::thread::hardware_concurrency()));
    http.new_task_queue = [threads] {
        return new httplib::ThreadPool(static_cast<size_t>(threads));
    };
    http.set_payload_max_length(settings.max_body_bytes);
    http.set_read_timeout(settings.read_timeout_s, 0);
    http.set_write_timeout(settings.read_timeout_s, 0);
    // headers and body go out in two writes: without TCP_NODELAY, Nagle's algorithm and the
    // client's delayed ACK hold the body back 40 ms
    http.set_tcp_nodelay(true);
    http.set_keep_alive_max_count(1000);
    http.set_keep_alive_timeout(settings.read_timeout_s);
    const State* s = &st;
    http.Get(R"(/route/v1/([^/]+)/([^/]+))",
             [s](const httplib::Request& req, httplib::Response& res) {
                 s->reply(res, [&] { return s->route(req.matches[1], req.matches[2], req); });
             });
    http.Get(R"(/destination/v1/([^/]+)(?:/([^/]*))?)",
             [s](const httplib::Request& req, httplib::Response& res) {
                 s->reply(res, [&] { return s->destination(req.matches[1], req.matches[2], req); });
             });
    http.Get(R"(/nearest/v1/([^/]+))", [s](const httplib::Request& req, httplib::Response& res) {
        s->reply(res, [&] { return s->nearest(req.matches[1], req); });
    });
    http.Get("/models", [s](const httplib::Request&, httplib::Response& res) {
        s->reply(res, [&] { return s->list_models(); });
    });
    http.Get("/", [](const httplib::Request&, httplib::Response& res) {
        res.set_content(kMapPage, "text/html; charset=utf-8");
    });
    http.Get(R"(/leaflet/(leaflet\.js|leaflet\.css))", [s](const httplib::Request& req,
                                                           httplib::Response& res) {
        const auto it = s->leaflet.find(req.matches[1]);
        if (it == s->leaflet.end()) {
            res.status = 404;
            res.set_content(
                json{{"code", "NotFound"}, {"message", "Leaflet is not installed on the server"}}
                    .dump(),
                "application/json");
            return;
        }
        res.set_content(it->second, it->first.ends_with(".js") ? "text/javascript" : "text/css");
    });
    http.Get(R"(/network/v1/([^/]+))", [s](const httplib::Request& req, httplib::Response& res) {
        try {
            res.set_content(s->served(req.matches[1]).network_geojson, "application/geo+json");
        } catch (const Refusal& r) {
            res.status = r.status;
            res.set_content(json{{"code", r.code}, {"message", r.message}}.dump(),
                            "application/json");
        }
    });
    http.Get("/health", [s](const httplib::Request&, httplib::Response& res) {
        s->reply(res, [&] { return json{{"models", s->models.size()}}; });
    });
    // Whatever httplib itself refuses (unknown path or method, a body over the limit, a
    // malformed request) gets the same JSON shape.
    http.set_error_handler([](const httplib::Request&, httplib::Response& res) {
        if (!res.body.empty()) return;
        const bool big = res.status == 413;
        const json body = {{"code", res.status == 404 ? "NotFound"
                                    : big             ? "TooBig"
                                                      : "InvalidQuery"},
                           {"message", res.status == 404 ? "no such endpoint"
                                       : big             ? "the request is too large"
                                                         : "the request is malformed"}};
        res.set_content(body.dump(), "application/json");
    });
    http.set_exception_handler(
        [](const httplib::Request&, httplib::Response& res, std::exception_ptr ep) {
            std::string what = "unknown error";
            try {
                std::rethrow_exception(ep);
            } catch (const std::exception& e) {
                what = e.what();
            } catch (...) {
            }
            res.status = 500;
            res.set_content(json{{"code", "InternalError"}, {"message", what}}.dump(),
                            "application/json");
        });
    http.set_logger([&st](const httplib::Request& req, const httplib::Response& res) {
        // a hostile request's bytes reach no terminal: printable ASCII only, 200 at most
        std::string target = req.method + " " + req.target.substr(0, 200);
        for (auto& c : target)
            if (c < 0x20 || c > 0x7e) c = '?';
        std::lock_guard lock(st.log_mutex);
        std::cerr << target << " " << res.status << "\n";
    });
    st.port = settings.port == 0
                  ? http.bind_to_any_port(settings.host)
                  : (http.bind_to_port(settings.host, settings.port) ? settings.port : -1);
    if (st.port <= 0)
        throw std::runtime_error("cannot listen on " + settings.host + ":" +
                                 std::to_string(settings.port));
}

Server::~Server() { stop(); }

int Server::port() const { return m_state->port; }

void Server::run() {
    std::cerr << "listening on http://" << m_state->settings.host << ":" << m_state->port << "\n";
    m_state->http.listen_after_bind();
    std::cerr << "stopped\n";
}

void Server::stop() { m_state->http.stop(); }

void Server::shutdown(double drain_s) {
    using clock = std::chrono::steady_clock;
    const auto deadline = clock::now() + std::chrono::duration<double>(drain_s);
    auto& st = *m_state;
    while (clock::now() < deadline) {
        const auto idle = clock::now().time_since_epoch().count() - st.last_start_ns.load();
        if (st.in_flight == 0 && idle > 100'000'000) break;
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    stop();
}

}  // namespace routepref::serve
