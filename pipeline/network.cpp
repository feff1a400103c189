#include "pipeline/network.hpp"

#include <sys/resource.h>

#include <chrono>
#include <iostream>

#include "graph/fingerprint.hpp"
#include "importers/network.hpp"

namespace routepref::pipeline {

Network load_network(const std::string& path, const std::string& vclass) {
    const auto start = std::chrono::steady_clock::now();
    importers::Diagnostics diag;
    std::cerr << "loading " << path << " ...\n";
    graph::RoadGraph g = importers::load_network(path, {vclass}, diag);
    const double s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::cerr << "loaded " << g.num_edges() << " edges, " << g.num_transitions()
              << " transitions in " << s << " s";
    if (diag.warning_count()) {
        std::cerr << "; " << diag.warning_count()
                  << " warnings, first: " << diag.messages().front();
    }
    std::cerr << "\n";
    std::string fingerprint = graph::fingerprint(g);
    return {path, vclass, std::move(g), std::move(fingerprint)};
}

double peak_rss_mb() {
    rusage ru{};
    getrusage(RUSAGE_SELF, &ru);
    return static_cast<double>(ru.ru_maxrss) / 1024.0;
}

}  // namespace routepref::pipeline
