// routepref serve: the HTTP query server (serve/server.hpp), stopped by SIGINT or SIGTERM.
#include <pthread.h>
#include <signal.h>

#include <iostream>
#include <thread>

#include "serve/server.hpp"
#include "tools/cli.hpp"

namespace routepref::tools {

namespace {

int serve(const serve::ServeSettings& settings) {
    // SIGINT and SIGTERM blocked here, before the server's threads start (they inherit the
    // mask), and waited for on a thread of their own: stopping the server is no work for a
    // signal handler.
    sigset_t stop_signals;
    sigemptyset(&stop_signals);
    sigaddset(&stop_signals, SIGINT);
    sigaddset(&stop_signals, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
    serve::Server server(settings);
    std::thread waiter([&] {
        int signal = 0;
        sigwait(&stop_signals, &signal);
        std::cerr << (signal == SIGINT ? "SIGINT" : "SIGTERM")
                  << ": answering the requests sent, then stopping\n";
        server.shutdown();
    });
    server.run();
    waiter.join();
    return 0;
}

}  // namespace

void add_serve_commands(CLI::App& app, Runner& run) {
    auto s = std::make_shared<serve::ServeSettings>();
    auto* c = app.add_subcommand("serve", "HTTP query server: routes, destinations, nearest roads");
    add_db_option(c, s->db);
    c->add_option("--model", s->models, "models to serve (comma-separated)")
        ->required()
        ->delimiter(',');
    c->add_option("--net", s->net, "network file (default: each model's own)");
    c->add_option("--host", s->host, "address to listen on")->capture_default_str();
    c->add_option("--port", s->port, "port (0: any free one)")->capture_default_str();
    c->add_option("--threads", s->threads, "worker threads (0: 8, or 2 per core)")
        ->capture_default_str();
    c->add_option("--max-alternatives", s->max_alternatives, "largest K a route may ask for")
        ->capture_default_str();
    c->add_option("--max-points", s->max_points, "most coordinates or edges in one query")
        ->capture_default_str();
    c->add_option("--max-body", s->max_body_bytes, "largest request body (bytes)")
        ->capture_default_str();
    c->add_option("--max-snap", s->max_snap_m, "a point farther from every road is off the map (m)")
        ->capture_default_str();
    c->add_option("--read-timeout", s->read_timeout_s, "drop a client silent this long (s)")
        ->capture_default_str();
    on_parsed(c, run, s, serve);
}

}  // namespace routepref::tools
