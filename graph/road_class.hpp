#pragma once
#include <array>
#include <cstdint>
#include <string_view>

namespace routepref::graph {

// Road classes, most important first. The mapping from network types is one table in
// road_class.cpp (road_class_from_type); `_link` roads fold into their road.
enum class RoadClass : std::uint8_t {
    motorway,
    trunk,
    primary,
    secondary,
    tertiary,
    unclassified,
    residential,
    living_street,
    service,
    other,
};
inline constexpr std::size_t kRoadClassCount = 10;

// Turn classes of a transition. Partial and sharp turns fold into left/right (see
// importers/sumo_net.cpp for SUMO's `dir` codes and graph/geometry.cpp for angles).
enum class TurnClass : std::uint8_t { straight, left, right, uturn };
inline constexpr std::size_t kTurnClassCount = 4;

std::string_view to_string(RoadClass c);
std::string_view to_string(TurnClass t);

// "highway.primary_link" -> primary, "primary" -> primary, "highway.footway" -> other.
// Returns other for unknown types; `known` (if given) says whether the type was recognised.
RoadClass road_class_from_type(std::string_view type, bool* known = nullptr);

constexpr std::array<RoadClass, kRoadClassCount> all_road_classes() {
    return {RoadClass::motorway,    RoadClass::trunk,         RoadClass::primary,
            RoadClass::secondary,   RoadClass::tertiary,      RoadClass::unclassified,
            RoadClass::residential, RoadClass::living_street, RoadClass::service,
            RoadClass::other};
}

}  // namespace routepref::graph
