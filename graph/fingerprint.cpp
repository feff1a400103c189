#include "graph/fingerprint.hpp"

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string_view>

namespace routepref::graph {

namespace {
class Fnv1a {
  public:
    void add(std::string_view s) {
        for (unsigned char c : s) m_h = (m_h ^ c) * 1099511628211ull;
        add_raw('\0');
    }
    template <class T>
    void add_raw(T value) {
        unsigned char bytes[sizeof(T)];
        std::memcpy(bytes, &value, sizeof(T));
        for (unsigned char c : bytes) m_h = (m_h ^ c) * 1099511628211ull;
    }
    std::uint64_t value() const { return m_h; }

  private:
    std::uint64_t m_h = 14695981039346656037ull;
};
}  // namespace

std::string fingerprint(const RoadGraph& g) {
    Fnv1a h;
    h.add_raw(static_cast<std::uint64_t>(g.num_edges()));
    for (std::size_t i = 0; i < g.num_edges(); ++i) {
        const EdgeIndex e(static_cast<std::uint32_t>(i));
        h.add(g.edge_id(e));
        h.add(g.junction_id(g.from_junction(e)));
        h.add(g.junction_id(g.to_junction(e)));
        h.add_raw(g.length_m(e));
        h.add_raw(g.speed_mps(e));
        h.add_raw(g.lanes(e));
        h.add_raw(static_cast<int>(g.road_class(e)));
        h.add_raw(g.traffic_light(e));
    }
    for (std::size_t t = 0; t < g.num_transitions(); ++t) {
        const TransitionIndex ti(static_cast<std::uint32_t>(t));
        h.add_raw(g.transition_source(ti).value());
        h.add_raw(g.transition_target(ti).value());
        h.add_raw(static_cast<int>(g.turn(ti)));
    }
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h.value()));
    return buf;
}

}  // namespace routepref::graph
