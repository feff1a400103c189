#pragma once
// Learned costs into SUMO: an edge weights file (meandata with a custom attribute) so that
// `duarouter -w FILE -x ATTRIBUTE --weights.minor-penalty 0` routes by a model. SUMO weights are
// per edge only: transition (turn) costs cannot be carried and are left out.
#include <Eigen/Core>
#include <ostream>
#include <string>

#include "graph/road_graph.hpp"

namespace routepref::predict {

void write_sumo_weights(std::ostream& out, const graph::RoadGraph& graph,
                        const Eigen::VectorXd& edge_cost,
                        const std::string& attribute = "routepref");

}  // namespace routepref::predict
