#pragma once
// A driver profile: the true weights simulated drivers (or sampled trips) follow.
// File format: docs/formats.md.
#include <Eigen/Core>
#include <string>
#include <vector>

namespace routepref::pipeline {

struct Profile {
    std::string name;
    std::vector<std::string> features;
    std::vector<double> weights;
    Eigen::VectorXd theta() const;  // the weights, ordered as features
};

// {"name": "...", "weights": {"travel_time": 1.0, ...}}. Throws importers::ParseError
// ("FILE:LINE: what") on malformed JSON, unknown features, and weights outside 0..kHeaviest.
constexpr double kHeaviest = 1e6;
Profile read_profile(const std::string& path);

}  // namespace routepref::pipeline
