// libFuzzer targets, one per reader (issue 19). Built with the `fuzz` preset (clang,
// -fsanitize=fuzzer,address,undefined); scripts/fuzz.sh runs them all. The target is chosen
// at compile time by ROUTEPREF_FUZZ_<NAME>.
//
// Each input is written to a file (the readers take paths, as the CLI does) and read. A clear
// error is fine; what counts as a finding, besides the sanitizers' reports and uncaught
// exceptions:
//  - an error message that is not valid UTF-8 or longer than 1000 bytes (a file's value
//    echoed in full);
//  - a logic_error, bad_alloc or JSON type error escaping a reader (a bug, not bad input);
//  - an accepted trace that breaks what the readers promise (trace_readers.hpp): finite
//    coordinates on Earth, times within ±1e10 s that increase along the trace, ids of at
//    most 256 bytes of valid UTF-8;
//  - an accepted network with a non-finite or non-positive length or speed;
//  - a server query (serve/query.hpp) accepted against its promises, or refused with a status
//    other than 400 and 413.
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "importers/diagnostics.hpp"
#include "importers/kubicka.hpp"
#include "importers/network.hpp"
#include "importers/osm_reader.hpp"
#include "importers/sumo_net.hpp"
#include "importers/trace_readers.hpp"
#include "importers/trip_file.hpp"
#include "pipeline/profile.hpp"
#include "serve/query.hpp"

namespace {

using namespace routepref;

[[noreturn]] void finding(const std::string& what) {
    std::fprintf(stderr, "FINDING: %s\n", importers::escaped(what, 2000).c_str());
    std::abort();
}

// A per-process file with the reader's suffix: the formats are told apart by name.
[[maybe_unused]] std::string write_input(const std::uint8_t* data, std::size_t size,
                                         const std::string& suffix) {
    const std::string path = "/tmp/routepref_fuzz_" + std::to_string(getpid()) + suffix;
    std::ofstream(path, std::ios::binary | std::ios::trunc)
        .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    return path;
}

void check_message(const char* message) {
    const std::string m = message;
    if (!importers::valid_utf8(m)) finding("message is not valid UTF-8: " + m);
    if (m.size() > 1000) finding("message of " + std::to_string(m.size()) + " bytes");
}

[[maybe_unused]] void check_traces(const std::vector<importers::Trace>& traces, bool lonlat) {
    for (const auto& t : traces) {
        if (t.id.size() > 256 || !importers::valid_utf8(t.id)) finding("trace id " + t.id);
        for (std::size_t i = 0; i < t.points.size(); ++i) {
            const auto& p = t.points[i];
            if (!std::isfinite(p.lon) || !std::isfinite(p.lat) || !std::isfinite(p.t) ||
                std::abs(p.t) > 1e10)
                finding("a fix that is not finite in trace " + t.id);
            if (lonlat && (std::abs(p.lat) > 90 || std::abs(p.lon) > 180))
                finding("a fix off the Earth in trace " + t.id);
            if (i > 0 && !(p.t > t.points[i - 1].t))
                finding("times that do not increase in trace " + t.id);
        }
    }
}

[[maybe_unused]] void check_point(const graph::GpsPoint& p) {
    if (!std::isfinite(p.lon) || !std::isfinite(p.lat) || std::abs(p.lat) > 90 ||
        std::abs(p.lon) > 180)
        finding("a query point that is not finite on the globe");
}

// A request as the server's handlers see it, from the input: the first byte picks the endpoint
// (R: route with a model, F: the fastest baseline, D: destination, N: nearest), up to '?' is
// the coordinates, then name=value pairs between '&' (already decoded, as httplib gives them).
[[maybe_unused]] void run_query(const std::string& text) {
    if (text.empty()) return;
    const auto question = std::min(text.find('?'), text.size());
    const std::string coordinates = text.substr(1, question - 1);
    serve::Params params;
    for (std::size_t at = question + 1; at < text.size();) {
        const auto end = std::min(text.find('&', at), text.size());
        const auto pair = text.substr(at, end - at);
        const auto eq = std::min(pair.find('='), pair.size());
        params.emplace(pair.substr(0, eq), eq < pair.size() ? pair.substr(eq + 1) : "");
        at = end + 1;
    }
    const serve::QueryLimits limits{10, 50};
    try {
        switch (text[0]) {
            case 'R':
            case 'F': {
                const auto q = serve::parse_route_query(text[0] == 'R' ? "p" : "fastest",
                                                        coordinates, params, limits);
                check_point(q.from), check_point(q.to);
                if (q.alternatives < 1 || q.alternatives > limits.max_alternatives ||
                    (q.baseline && q.alternatives != 1) || q.baseline != (text[0] == 'F'))
                    finding("route alternatives out of range accepted");
                break;
            }
            case 'D': {
                const auto q = serve::parse_destination_query(coordinates, params, limits);
                if (q.fixes.empty() == q.edge_ids.empty() || q.fixes.size() > limits.max_points ||
                    q.edge_ids.size() > limits.max_points)
                    finding("a destination query with fixes and edges, neither, or too many");
                for (const auto& p : q.fixes) check_point(p);
                for (const auto& id : q.edge_ids)
                    if (id.empty()) finding("an empty edge id accepted");
                if (q.k < 1 || q.k > 100 || q.cell_m < 10 || q.cell_m > 100000)
                    finding("destination k or cell out of range accepted");
                break;
            }
            case 'N':
                check_point(serve::parse_nearest_query(coordinates));
                break;
            default:
                return;
        }
    } catch (const serve::Refusal& r) {
        if (r.status != 400 && r.status != 413)
            finding("a refusal with status " + std::to_string(r.status));
        check_message(r.message.c_str());
    } catch (const std::exception& e) {
        finding(std::string("the query parser threw what is not a Refusal: ") + e.what());
    }
}

[[maybe_unused]] void check_graph(const graph::RoadGraph& g) {
    for (std::uint32_t e = 0; e < g.num_edges(); ++e) {
        const graph::EdgeIndex i(e);
        if (!(g.length_m(i) > 0) || !std::isfinite(g.length_m(i)) || !(g.speed_mps(i) > 0) ||
            !std::isfinite(g.speed_mps(i)) || g.lanes(i) < 1)
            finding("edge " + g.edge_id(i) + " with a bad length, speed or lane count");
        if (!importers::valid_utf8(g.edge_id(i)) || !importers::valid_utf8(g.name(i)))
            finding("edge id or name not valid UTF-8");
    }
}

// The network trip files are read against: the project's crossing (data/cross.net.xml).
[[maybe_unused]] const graph::RoadGraph& cross_graph() {
    static const graph::RoadGraph g = [] {
        importers::Diagnostics d;
        return importers::read_sumo_net(ROUTEPREF_SOURCE_DIR "/data/cross.net.xml", {}, d);
    }();
    return g;
}

void run(const std::uint8_t* data, std::size_t size) {
    importers::Diagnostics d;
#if defined(ROUTEPREF_FUZZ_SUMO_NET)
    check_graph(importers::read_sumo_net(write_input(data, size, ".net.xml"), {}, d));
#elif defined(ROUTEPREF_FUZZ_OSM_XML)
    check_graph(importers::read_osm(write_input(data, size, ".osm"), {}, d));
#elif defined(ROUTEPREF_FUZZ_CSV_TRACES)
    const auto path = write_input(data, size, ".csv");
    check_traces(importers::read_csv_traces(path), true);
    std::vector<importers::ParseError> skipped;
    check_traces(importers::read_csv_traces(path, {}, &skipped), true);
    for (const auto& e : skipped) check_message(e.what());
#elif defined(ROUTEPREF_FUZZ_GPX)
    check_traces(importers::read_gpx(write_input(data, size, ".gpx")), true);
#elif defined(ROUTEPREF_FUZZ_FCD)
    check_traces(importers::read_traces(write_input(data, size, ".xml"), "fcd", {}, nullptr), true);
#elif defined(ROUTEPREF_FUZZ_PORTO_CSV)
    check_traces(importers::read_porto_csv(write_input(data, size, ".csv")), true);
#elif defined(ROUTEPREF_FUZZ_TRIP_FILE)
    const auto trips = importers::read_trip_file(write_input(data, size, ".txt"), cross_graph());
    for (const auto& t : trips)
        if (t.edges.empty()) finding("an empty trip accepted");
#elif defined(ROUTEPREF_FUZZ_KUBICKA)
    // the three files of a track folder, separated by lines of "==="
    const std::string text(reinterpret_cast<const char*>(data), size);
    const std::string dir = "/tmp/routepref_fuzz_" + std::to_string(getpid()) + "_k/t";
    std::filesystem::create_directories(dir);
    std::size_t from = 0;
    for (const char* part : {".nodes", ".arcs", ".track", ".route"}) {
        const auto to = std::min(text.find("\n===\n", from), text.size());
        std::ofstream(dir + "/t" + part, std::ios::binary | std::ios::trunc)
            << text.substr(std::min(from, text.size()), to - std::min(from, text.size()));
        from = to + 5;
    }
    const auto track = importers::read_kubicka(dir);
    check_graph(track.graph);
#elif defined(ROUTEPREF_FUZZ_QUERY)
    run_query(std::string(reinterpret_cast<const char*>(data), size));
#elif defined(ROUTEPREF_FUZZ_PROFILE)
    const auto p = pipeline::read_profile(write_input(data, size, ".json"));
    for (double w : p.weights)
        if (!(w >= 0 && w <= pipeline::kHeaviest)) finding("a weight out of range accepted");
    (void)nlohmann::json(p.name).dump();  // throws on invalid UTF-8
#else
#error "define one ROUTEPREF_FUZZ_<NAME>"
#endif
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    try {
        run(data, size);
    } catch (const nlohmann::json::type_error& e) {
        finding(std::string("JSON type error: ") + e.what());
    } catch (const std::logic_error& e) {
        finding(std::string("logic error: ") + e.what());
    } catch (const std::bad_alloc&) {
        finding("out of memory");
    } catch (const std::exception& e) {
        check_message(e.what());  // a clear error: the expected way to refuse bad input
    }
    return 0;
}
