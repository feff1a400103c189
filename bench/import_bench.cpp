// Import benchmark: time to read a SUMO network into RoadGraph next to pugixml (the DOM parser
// the reader used before it streamed) and expat (the streaming parser it uses) merely parsing
// the same file (pugixml load_file: read + parse, no walk; expat: read + parse, no handlers;
// plain files only), side by side.
// Usage: import_bench NET.net.xml [runs]  -> Google Benchmark JSON (warm: repeated runs in one
//                                            process, memory already mapped; median aggregates)
//        import_bench --once parse|expat|import NET -> seconds, peak MB, edges of one cold run
//        import_bench MAP.osm.pbf            -> time and peak memory of one OSM import
#include <benchmark/benchmark.h>
#include <expat.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <pugixml.hpp>
#include <vector>

#include "importers/network.hpp"
#include "importers/sumo_net.hpp"

namespace {

// expat through the whole file, no handlers: false where it is not well-formed XML
bool expat_parse(const char* path) {
    std::FILE* f = std::fopen(path, "rb");
    if (!f) return false;
    XML_Parser parser = XML_ParserCreate(nullptr);
    bool ok = true;
    for (bool last = false; ok && !last;) {
        constexpr int kChunk = 1 << 20;
        void* buffer = XML_GetBuffer(parser, kChunk);
        const auto got = static_cast<int>(std::fread(buffer, 1, kChunk, f));
        last = got == 0;
        ok = XML_ParseBuffer(parser, got, last) == XML_STATUS_OK;
    }
    XML_ParserFree(parser);
    std::fclose(f);
    return ok;
}

}  // namespace

int main(int argc, char** argv) {
    using clock = std::chrono::steady_clock;
    // --once parse|expat|import NET: one cold run in this fresh process (what a CLI call pays:
    // file read, page faults and all); the script alternates the kinds and takes medians.
    if (argc == 4 && std::string(argv[1]) == "--once") {
        const auto t0 = clock::now();
        std::size_t edges = 0;
        if (std::string(argv[2]) == "parse") {
            pugi::xml_document doc;
            if (!doc.load_file(argv[3])) return 1;
        } else if (std::string(argv[2]) == "expat") {
            if (!expat_parse(argv[3])) return 1;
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
    // Warm: Google Benchmark, the two side by side in one process, `runs` repetitions each;
    // the script takes the ratio of the medians.
    benchmark::RegisterBenchmark("pugixml_parse",
                                 [path](benchmark::State& st) {
                                     for (auto _ : st) {
                                         pugi::xml_document doc;
                                         if (!doc.load_file(path.c_str()))
                                             st.SkipWithError("pugixml cannot parse the file");
                                     }
                                 })
        ->Iterations(1)
        ->Repetitions(runs)
        ->ReportAggregatesOnly(true);
    benchmark::RegisterBenchmark("expat_parse",
                                 [path](benchmark::State& st) {
                                     for (auto _ : st)
                                         if (!expat_parse(path.c_str()))
                                             st.SkipWithError("expat cannot parse the file");
                                 })
        ->Iterations(1)
        ->Repetitions(runs)
        ->ReportAggregatesOnly(true);
    benchmark::RegisterBenchmark(
        "import",
        [path](benchmark::State& st) {
            for (auto _ : st) {
                routepref::importers::Diagnostics diag;
                benchmark::DoNotOptimize(routepref::importers::read_sumo_net(path, {}, diag));
            }
        })
        ->Iterations(1)
        ->Repetitions(runs)
        ->ReportAggregatesOnly(true);
    int bargc = 2;
    char format[] = "--benchmark_format=json";
    char* bargv[] = {argv[0], format, nullptr};
    benchmark::Initialize(&bargc, bargv);
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
}
