#include "importers/porto_reader.hpp"

#include <algorithm>
#include <charconv>
#include <fstream>

namespace routepref::importers {

namespace {

// Splits one CSV row: commas outside double quotes; quotes are removed ("" is a quote).
std::vector<std::string> split_csv(const std::string& row) {
    std::vector<std::string> out(1);
    bool quoted = false;
    for (std::size_t i = 0; i < row.size(); ++i) {
        const char c = row[i];
        if (c == '"') {
            if (quoted && i + 1 < row.size() && row[i + 1] == '"')
                out.back() += '"', ++i;
            else
                quoted = !quoted;
        } else if (c == ',' && !quoted) {
            out.emplace_back();
        } else if (c != '\r') {
            out.back() += c;
        }
    }
    return out;
}

}  // namespace

std::vector<PortoTrip> read_porto_csv(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw ParseError(path, 0, "cannot open file");
    std::string line;
    if (!std::getline(in, line)) throw ParseError(path, 1, "empty file");
    const auto header = split_csv(line);
    auto column = [&](const char* name) {
        const auto it = std::find(header.begin(), header.end(), name);
        if (it == header.end())
            throw ParseError(path, 1, std::string("no column ") + name + " in the header");
        return static_cast<std::size_t>(it - header.begin());
    };
    const auto c_id = column("TRIP_ID"), c_time = column("TIMESTAMP"), c_poly = column("POLYLINE");
    std::vector<PortoTrip> trips;
    for (std::size_t n = 2; std::getline(in, line); ++n) {
        if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
        const auto f = split_csv(line);
        auto bad = [&](const std::string& what) {
            throw ParseError(path, n, what + " in row: " + line.substr(0, 200));
        };
        if (f.size() != header.size()) bad("expected " + std::to_string(header.size()) + " fields");
        PortoTrip trip;
        trip.id = f[c_id];
        trip.line = n;
        double t0 = 0;
        {
            const auto& s = f[c_time];
            auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), t0);
            if (ec != std::errc() || p != s.data() + s.size()) bad("TIMESTAMP is not a number");
        }
        // [[lon,lat],[lon,lat],...]: read the numbers in order, two per point
        const std::string& poly = f[c_poly];
        std::vector<double> v;
        for (std::size_t i = 0; i < poly.size();) {
            const char c = poly[i];
            if (c == '-' || (c >= '0' && c <= '9')) {
                double x = 0;
                auto [p, ec] = std::from_chars(poly.data() + i, poly.data() + poly.size(), x);
                if (ec != std::errc()) bad("POLYLINE has a bad number");
                v.push_back(x);
                i = static_cast<std::size_t>(p - poly.data());
            } else if (c == '[' || c == ']' || c == ',' || c == ' ') {
                ++i;
            } else {
                bad(std::string("POLYLINE has '") + c + "'");
            }
        }
        if (v.size() % 2) bad("POLYLINE has an odd number of coordinates");
        for (std::size_t k = 0; k + 1 < v.size(); k += 2)
            trip.points.push_back({v[k], v[k + 1], t0 + 15.0 * static_cast<double>(k / 2)});
        trips.push_back(std::move(trip));
    }
    return trips;
}

}  // namespace routepref::importers
