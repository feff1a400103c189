#include "importers/trace_split.hpp"

#include "graph/geometry.hpp"

namespace routepref::importers {

std::vector<PointRange> split_trips(const std::vector<graph::GpsPoint>& p, const SplitOptions& o) {
    std::vector<PointRange> out;
    const std::size_t n = p.size();
    std::size_t start = 0;
    auto close = [&](std::size_t last) {
        if (last > start) out.push_back({start, last});
    };
    auto near = [&](std::size_t a, std::size_t b) {
        return graph::haversine_m({p[a].lon, p[a].lat}, {p[b].lon, p[b].lat}) <= o.stop_radius_m;
    };
    for (std::size_t i = 0; i < n; ++i) {
        std::size_t j = i;  // the last point of the stay around point i
        while (j + 1 < n && p[j + 1].t - p[j].t <= o.max_gap_s && near(i, j + 1)) ++j;
        if (p[j].t - p[i].t > o.max_stop_s) {
            close(i);
            start = i = j;
        }
        if (i + 1 < n && p[i + 1].t - p[i].t > o.max_gap_s) {
            close(i);
            start = i + 1;
        }
    }
    if (n) close(n - 1);
    return out;
}

}  // namespace routepref::importers
