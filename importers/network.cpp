#include "importers/network.hpp"

namespace routepref::importers {

graph::RoadGraph load_network(const std::string& path, const NetworkOptions& options,
                              Diagnostics& diagnostics) {
    if (path.ends_with(".net.xml") || path.ends_with(".net.xml.gz") || path.ends_with(".xml"))
        return read_sumo_net(path, SumoNetOptions{options.vclass}, diagnostics);
    throw ParseError(path, 0, "unknown network format (expected .net.xml or .net.xml.gz)");
}

}  // namespace routepref::importers
