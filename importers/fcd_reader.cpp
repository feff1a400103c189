#include "importers/fcd_reader.hpp"

#include <algorithm>
#include <charconv>
#include <pugixml.hpp>

#include "importers/sumo_net.hpp"  // read_maybe_gzipped

namespace routepref::importers {

namespace {
std::size_t line_at(const std::string& text, std::ptrdiff_t offset) {
    const auto end = text.begin() + std::clamp<std::ptrdiff_t>(
                                        offset, 0, static_cast<std::ptrdiff_t>(text.size()));
    return static_cast<std::size_t>(std::count(text.begin(), end, '\n')) + 1;
}
}  // namespace

FcdTraces read_fcd(const std::string& path) {
    const std::string text = read_maybe_gzipped(path);
    pugi::xml_document doc;
    const auto r = doc.load_buffer(text.data(), text.size());
    if (!r)
        throw ParseError(path, line_at(text, r.offset),
                         std::string("malformed XML: ") + r.description());
    const pugi::xml_node root = doc.child("fcd-export");
    if (!root) throw ParseError(path, 0, "no <fcd-export>: not SUMO floating car data");
    FcdTraces out;
    auto number = [&](pugi::xml_node n, const char* name) {
        const std::string_view s = n.attribute(name).value();
        double v = 0;
        auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
        if (s.empty() || ec != std::errc() || p != s.data() + s.size())
            throw ParseError(path, line_at(text, n.offset_debug()),
                             std::string("<") + n.name() + "> " + name + "=\"" + std::string(s) +
                                 "\" is not a number");
        return v;
    };
    for (pugi::xml_node step : root.children("timestep")) {
        const double t = number(step, "time");
        for (pugi::xml_node v : step.children("vehicle")) {
            out.by_vehicle[v.attribute("id").value()].push_back(
                {number(v, "x"), number(v, "y"), t});
        }
    }
    return out;
}

}  // namespace routepref::importers
