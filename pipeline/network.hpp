#pragma once
// A road network as the pipeline uses it: the graph, the file and vehicle class it was loaded
// with, and its content fingerprint (computed once; the store keys trips and models by it).
#include <string>

#include "graph/road_graph.hpp"

namespace routepref::pipeline {

struct Network {
    std::string path;
    std::string vclass;
    graph::RoadGraph graph;
    std::string fingerprint;
};

// Loads a network for one vehicle class, reporting time and warnings on stderr. Throws on
// bad input (file, line, what).
Network load_network(const std::string& path, const std::string& vclass);

// Peak resident memory of this process so far (MB).
double peak_rss_mb();

}  // namespace routepref::pipeline
