#include "graph/geometry.hpp"

#include <charconv>
#include <cmath>
#include <numbers>

namespace routepref::graph {

double haversine_m(LonLat a, LonLat b) {
    constexpr double kEarthRadius = 6371008.8;
    constexpr double kRad = std::numbers::pi / 180.0;
    const double dlat = (b.lat - a.lat) * kRad;
    const double dlon = (b.lon - a.lon) * kRad;
    const double h =
        std::sin(dlat / 2) * std::sin(dlat / 2) +
        std::cos(a.lat * kRad) * std::cos(b.lat * kRad) * std::sin(dlon / 2) * std::sin(dlon / 2);
    return 2 * kEarthRadius * std::asin(std::min(1.0, std::sqrt(h)));
}

double polyline_length_m(std::span<const XY> shape) {
    double total = 0;
    for (std::size_t i = 1; i < shape.size(); ++i)
        total += std::hypot(shape[i].x - shape[i - 1].x, shape[i].y - shape[i - 1].y);
    return total;
}

double turn_angle_deg(std::span<const XY> in, std::span<const XY> out) {
    if (in.size() < 2 || out.size() < 2) return 0;
    const XY a = in[in.size() - 2], b = in[in.size() - 1];
    const XY c = out[0], d = out[1];
    const double h1 = std::atan2(b.y - a.y, b.x - a.x);
    const double h2 = std::atan2(d.y - c.y, d.x - c.x);
    double deg = (h2 - h1) * 180.0 / std::numbers::pi;
    while (deg <= -180) deg += 360;
    while (deg > 180) deg -= 360;
    return deg;
}

TurnClass turn_class_from_angle(double angle_deg) {
    const double a = std::abs(angle_deg);
    if (a < 30) return TurnClass::straight;
    if (a > 150) return TurnClass::uturn;
    return angle_deg > 0 ? TurnClass::left : TurnClass::right;
}

std::optional<LonLat> parse_lonlat(std::string_view text) {
    const auto comma = text.find(',');
    if (comma == std::string_view::npos) return std::nullopt;
    LonLat p;
    const auto a = std::from_chars(text.data(), text.data() + comma, p.lon);
    const auto b = std::from_chars(text.data() + comma + 1, text.data() + text.size(), p.lat);
    if (a.ec != std::errc() || a.ptr != text.data() + comma || b.ec != std::errc() ||
        b.ptr != text.data() + text.size())
        return std::nullopt;
    return p;
}

}  // namespace routepref::graph
