#include "predict/sumo_weights.hpp"

#include <cstdio>

namespace routepref::predict {

void write_sumo_weights(std::ostream& out, const graph::RoadGraph& graph,
                        const Eigen::VectorXd& edge_cost, const std::string& attribute) {
    out << "<meandata>\n  <interval id=\"routepref\" begin=\"0\" end=\"1000000000\">\n";
    char buf[32];
    for (std::uint32_t e = 0; e < graph.num_edges(); ++e) {
        std::snprintf(buf, sizeof buf, "%.17g", edge_cost[e]);  // round-trips the double
        out << "    <edge id=\"" << graph.edge_id(graph::EdgeIndex(e)) << "\" " << attribute
            << "=\"" << buf << "\"/>\n";
    }
    out << "  </interval>\n</meandata>\n";
}

}  // namespace routepref::predict
