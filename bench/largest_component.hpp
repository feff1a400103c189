#pragma once
// The benchmarks' networks: a file's car edges cut to their largest strongly connected
// component, where every origin reaches every destination.
#include <string>
#include <vector>

#include "graph/shortest_path.hpp"
#include "importers/network.hpp"

namespace routepref::bench {

inline graph::RoadGraph largest_component(const std::string& path) {
    importers::Diagnostics diag;
    const auto full = importers::load_network(path, {"passenger"}, diag);
    const auto comp = graph::strong_components(full);
    std::vector<bool> keep(full.num_edges());
    for (std::size_t e = 0; e < keep.size(); ++e) keep[e] = comp.component[e] == 0;
    return graph::induced_subgraph(full, keep);
}

}  // namespace routepref::bench
