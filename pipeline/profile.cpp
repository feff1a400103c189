#include "pipeline/profile.hpp"

#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "graph/features.hpp"

namespace routepref::pipeline {

using nlohmann::json;

Eigen::VectorXd Profile::theta() const {
    return Eigen::Map<const Eigen::VectorXd>(weights.data(),
                                             static_cast<Eigen::Index>(weights.size()));
}

Profile read_profile(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw std::runtime_error(path + ": cannot open profile");
    json j;
    try {
        j = json::parse(in);
    } catch (const json::parse_error& e) {
        throw std::runtime_error(path + ": not valid JSON: " + e.what());
    }
    if (!j.is_object() || !j.contains("weights") || !j["weights"].is_object())
        throw std::runtime_error(
            path + ": a profile needs {\"name\": ..., \"weights\": {feature: weight}}");
    Profile p;
    p.name = j.value("name", std::string("profile"));
    for (const auto& [feature, w] : j["weights"].items()) {
        graph::feature_kind(feature);  // throws on unknown names
        if (!w.is_number() || w.get<double>() < 0)
            throw std::runtime_error(path + ": weight of '" + feature + "' must be a number >= 0");
        p.features.push_back(feature);
        p.weights.push_back(w.get<double>());
    }
    if (p.features.empty()) throw std::runtime_error(path + ": the profile has no weights");
    return p;
}

}  // namespace routepref::pipeline
