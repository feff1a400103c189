#include "pipeline/profile.hpp"

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "graph/features.hpp"
#include "importers/diagnostics.hpp"

namespace routepref::pipeline {

using nlohmann::json;

Eigen::VectorXd Profile::theta() const {
    return Eigen::Map<const Eigen::VectorXd>(weights.data(),
                                             static_cast<Eigen::Index>(weights.size()));
}

Profile read_profile(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::runtime_error(path + ": cannot open profile");
    std::ostringstream bytes;
    bytes << in.rdbuf();
    const std::string text = bytes.str();
    // The line of a key's first occurrence after `from` (nlohmann keeps no positions).
    auto line_of_key = [&](const std::string& key, std::size_t from = 0) {
        const auto at = text.find(json(key).dump(), from);
        return at == std::string::npos
                   ? 0
                   : importers::line_at_offset(text, static_cast<std::ptrdiff_t>(at));
    };
    json j;
    try {
        j = json::parse(text);
    } catch (const json::parse_error& e) {
        // e.byte is 1-based: the byte where the parser stopped
        throw importers::ParseError(
            path, importers::line_at_offset(text, static_cast<std::ptrdiff_t>(e.byte) - 1),
            "not valid JSON: " + importers::escaped(e.what(), 300));
    }
    if (!j.is_object() || !j.contains("weights") || !j["weights"].is_object())
        throw importers::ParseError(
            path, 0, "a profile needs {\"name\": ..., \"weights\": {feature: weight}}");
    Profile p;
    if (j.contains("name") && (!j["name"].is_string() || j["name"].get<std::string>().empty() ||
                               j["name"].get<std::string>().size() > 256))
        throw importers::ParseError(path, line_of_key("name"),
                                    "\"name\" must be a string of 1 to 256 bytes");
    p.name = j.value("name", std::string("profile"));
    const auto weights_at = text.find("\"weights\"");
    for (const auto& [feature, w] : j["weights"].items()) {
        const auto line = line_of_key(feature, weights_at);
        try {
            graph::feature_kind(feature);  // throws on unknown names
        } catch (const std::exception& e) {
            throw importers::ParseError(path, line, e.what());
        }
        if (!w.is_number() || !(w.get<double>() >= 0 && w.get<double>() <= kHeaviest))
            throw importers::ParseError(path, line,
                                        "weight of '" + feature + "' must be a number from 0 to " +
                                            json(kHeaviest).dump() + ", not " +
                                            w.dump().substr(0, 60));
        p.features.push_back(feature);
        p.weights.push_back(w.get<double>());
    }
    if (p.features.empty()) throw importers::ParseError(path, 0, "the profile has no weights");
    return p;
}

}  // namespace routepref::pipeline
