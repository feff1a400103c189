#include "graph/road_class.hpp"

#include <utility>

namespace routepref::graph {

std::string_view to_string(RoadClass c) {
    switch (c) {
        case RoadClass::motorway:
            return "motorway";
        case RoadClass::trunk:
            return "trunk";
        case RoadClass::primary:
            return "primary";
        case RoadClass::secondary:
            return "secondary";
        case RoadClass::tertiary:
            return "tertiary";
        case RoadClass::unclassified:
            return "unclassified";
        case RoadClass::residential:
            return "residential";
        case RoadClass::living_street:
            return "living_street";
        case RoadClass::service:
            return "service";
        case RoadClass::other:
            return "other";
    }
    return "other";
}

std::string_view to_string(TurnClass t) {
    switch (t) {
        case TurnClass::straight:
            return "straight";
        case TurnClass::left:
            return "left";
        case TurnClass::right:
            return "right";
        case TurnClass::uturn:
            return "uturn";
    }
    return "straight";
}

// The one table from network road types to classes. OSM `highway=*` values and SUMO's
// `highway.*` types share it. `road` (OSM: unknown type) counts as unclassified; `track`,
// footways, rail and everything else is `other`.
RoadClass road_class_from_type(std::string_view type, bool* known) {
    static constexpr std::pair<std::string_view, RoadClass> kTable[] = {
        {"motorway", RoadClass::motorway},
        {"trunk", RoadClass::trunk},
        {"primary", RoadClass::primary},
        {"secondary", RoadClass::secondary},
        {"tertiary", RoadClass::tertiary},
        {"unclassified", RoadClass::unclassified},
        {"road", RoadClass::unclassified},
        {"residential", RoadClass::residential},
        {"living_street", RoadClass::living_street},
        {"service", RoadClass::service},
    };
    // SUMO may join types ("highway.service|railway.tram"): the first names the road.
    type = type.substr(0, type.find('|'));
    if (type.starts_with("highway.")) type.remove_prefix(8);
    if (type.ends_with("_link")) type.remove_suffix(5);
    for (const auto& [name, cls] : kTable) {
        if (type == name) {
            if (known) *known = true;
            return cls;
        }
    }
    if (known) *known = false;
    return RoadClass::other;
}

}  // namespace routepref::graph
