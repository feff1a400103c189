#pragma once
// routepref serve: route and destination questions over HTTP, in the shape OSRM's users know.
// Models, their networks, factorisations and matchers are loaded once and shared by a fixed
// pool of worker threads; every answer is pipeline/answers.hpp's, the command line's JSON.
//
//   GET /route/v1/{model}/{lon},{lat};{lon},{lat}?alternatives=K&geometries=geojson
//   GET /destination/v1/{model}/{lon},{lat};...?k=5&cell=250   or /destination/v1/{model}?edges=A,B
//   GET /nearest/v1/{lon},{lat}?model=NAME
//   GET /models, GET /health
// {model} is a served model's name, or `fastest` / `shortest` (the baselines, on the first
// model's network) for routes. Answers carry "code": "Ok"; errors are
// {"code": "InvalidQuery" | "InvalidOptions" | "NoSegment" | "NoRoute" | "NotFound" |
//  "TooBig" | "Unavailable" | "InternalError", "message": "..."} with 400, 404, 413, 503 or 500.
#include <atomic>
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

namespace routepref::serve {

struct ServeSettings {
    std::string db = "routepref.db";
    std::vector<std::string> models;  // at least one
    std::string net;                  // default: each model's own network
    std::string host = "127.0.0.1";
    int port = 5000;  // 0: any free port
    int threads = 0;  // 0: 8, or 2 per core where there are more
    int max_alternatives = 10;
    std::size_t max_points = 1000;           // fixes of a destination query, coordinates
    std::size_t max_body_bytes = 64 * 1024;  // no endpoint takes a body
    double max_snap_m = 1000;                // a point farther from every road is off the map
    int read_timeout_s = 5;                  // a client slower than this is dropped
    // Leaflet for the map page at / (Debian's libjs-leaflet); where it is missing the page
    // says so and everything else works.
    std::string leaflet_dir = "/usr/share/javascript/leaflet";
};

class Server {
  public:
    // Loads every model (throws as pipeline::OpenModel does) and binds the port.
    explicit Server(const ServeSettings& settings);
    ~Server();
    Server(const Server&) = delete;
    Server& operator=(const Server&) = delete;

    int port() const;  // the bound port (the chosen one for port 0)
    // Serves until stop() or shutdown().
    void run();
    // Stops listening now; requests being answered finish. Safe from any thread (not from a
    // signal handler: serve's command waits for signals on a thread of its own).
    void stop();
    // The graceful stop: goes on answering until no request has been in flight for 100 ms
    // (at most `drain_s`), so that a request a client has sent is answered, then stop().
    void shutdown(double drain_s = 10);

  private:
    struct State;
    std::unique_ptr<State> m_state;
};

}  // namespace routepref::serve
