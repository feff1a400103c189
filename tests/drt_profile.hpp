#pragma once
// The DRT network (SUMO's Berlin-Adlershof) and the known driver profile that the weight
// recovery and evaluation tests sample from (the same weights as data/profiles/cautious.json).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "graph/features.hpp"
#include "importers/sumo_net.hpp"

namespace routepref::testing {

inline const std::string kDrtNet = "/usr/share/sumo/tools/game/DRT/osm.net.xml";

inline const std::vector<std::string>& profile_features() {
    static const std::vector<std::string> names = {"travel_time",       "traffic_light",
                                                   "class_residential", "turn_left",
                                                   "turn_right",        "turn_uturn"};
    return names;
}

inline Eigen::VectorXd profile_weights() {
    return (Eigen::VectorXd(6) << 0.1, 1.0, 0.8, 1.2, 0.4, 3.0).finished();
}

inline graph::RoadGraph drt_graph() {
    importers::Diagnostics diag;
    return importers::read_sumo_net(kDrtNet, {}, diag);
}

}  // namespace routepref::testing
