// Import benchmark: time to read a SUMO network into RoadGraph next to pugixml merely parsing
// the same file (pugixml load_file: read + parse, no walk; plain files only), measured side by
// side, medians of N runs. Usage: import_bench NET.net.xml [runs]   -> one JSON line on stdout
// (warm: repeated runs
//                                            in one process, memory already mapped)
//        import_bench --once parse|import NET -> seconds, peak MB, edges of one cold run
//        import_bench MAP.osm.pbf            -> time and peak memory of one OSM import
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <iostream>
#include <pugixml.hpp>
#include <vector>

#include "importers/network.hpp"
#include "importers/sumo_net.hpp"

int main(int argc, char** argv) {
    using clock = std::chrono::steady_clock;
    // --once parse|import NET: one cold run in this fresh process (what a CLI call pays:
    // file read, page faults and all); the script alternates both kinds and takes medians.
    if (argc == 4 && std::string(argv[1]) == "--once") {
        const auto t0 = clock::now();
        std::size_t edges = 0;
        if (std::string(argv[2]) == "parse") {
            pugi::xml_document doc;
            if (!doc.load_file(argv[3])) return 1;
        } else {
            routepref::importers::Diagnostics diag;
            edges = routepref::importers::load_network(argv[3], {}, diag).num_edges();
        }
        rusage ru{};
        getrusage(RUSAGE_SELF, &ru);
        std::cout << std::chrono::duration<double>(clock::now() - t0).count() << " "
                  << ru.ru_maxrss / 1024.0 << " " << edges << "\n";
        return 0;
    }
    if (argc < 2) {
        std::cerr << "usage: import_bench NET.net.xml [runs]\n";
        return 2;
    }
    const std::string path = argv[1];
    const int runs = argc > 2 ? std::atoi(argv[2]) : 7;
    if (!path.ends_with(".net.xml")) {  // OSM: import time and peak memory of one fresh run
        const auto t0 = clock::now();
        routepref::importers::Diagnostics diag;
        const auto g = routepref::importers::load_network(path, {}, diag);
        const double s = std::chrono::duration<double>(clock::now() - t0).count();
        rusage ru{};
        getrusage(RUSAGE_SELF, &ru);
        std::cout << "{\"net\": \"" << path << "\", \"edges\": " << g.num_edges()
                  << ", \"import_s\": " << s << ", \"peak_rss_mb\": " << ru.ru_maxrss / 1024.0
                  << "}\n";
        return 0;
    }
    std::vector<double> ours, parse_only;
    std::size_t edges = 0;
    for (int r = 0; r < runs; ++r) {
        auto t0 = clock::now();
        {
            pugi::xml_document doc;
            if (!doc.load_file(path.c_str())) return 1;
        }
        auto t1 = clock::now();
        routepref::importers::Diagnostics diag;
        edges = routepref::importers::read_sumo_net(path, {}, diag).num_edges();
        auto t2 = clock::now();
        parse_only.push_back(std::chrono::duration<double>(t1 - t0).count());
        ours.push_back(std::chrono::duration<double>(t2 - t1).count());
    }
    auto median = [](std::vector<double> v) {
        std::sort(v.begin(), v.end());
        return v[v.size() / 2];
    };
    rusage ru{};
    getrusage(RUSAGE_SELF, &ru);
    std::cout << "{\"net\": \"" << path << "\", \"edges\": " << edges
              << ", \"import_s\": " << median(ours)
              << ", \"pugixml_parse_s\": " << median(parse_only)
              << ", \"ratio\": " << median(ours) / median(parse_only)
              << ", \"peak_rss_mb\": " << ru.ru_maxrss / 1024.0 << "}\n";
}
