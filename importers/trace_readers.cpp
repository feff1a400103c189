#include "importers/trace_readers.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <pugixml.hpp>
#include <sstream>

#include "importers/sumo_net.hpp"  // read_maybe_gzipped

namespace routepref::importers {

namespace {

// A finite number and nothing else (from_chars alone also takes "nan" and "inf").
bool parse_number(std::string_view s, double& v) {
    while (!s.empty() && s.front() == ' ') s.remove_prefix(1);
    while (!s.empty() && (s.back() == ' ' || s.back() == '\r')) s.remove_suffix(1);
    auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    return !s.empty() && ec == std::errc() && p == s.data() + s.size() && std::isfinite(v);
}

// What is wrong with a fix, or nothing. Times beyond 1e10 s (the year 2286) are no clock's;
// speeds beyond 1000 m/s are no car's.
std::string bad_fix(const graph::GpsPoint& p, bool lonlat) {
    if (std::abs(p.t) > 1e10) return "time " + std::to_string(p.t) + " s is out of range";
    if (lonlat && std::abs(p.lat) > 90)
        return "latitude " + std::to_string(p.lat) + " is beyond ±90";
    if (lonlat && std::abs(p.lon) > 180)
        return "longitude " + std::to_string(p.lon) + " is beyond ±180";
    if (!std::isnan(p.speed) && (p.speed < 0 || p.speed > 1000))
        return "speed " + std::to_string(p.speed) + " m/s is out of range";
    if (!std::isnan(p.heading) && std::abs(p.heading) > 720)
        return "heading " + std::to_string(p.heading) + " is out of range";
    return {};
}

// What is wrong with a trace id, or nothing: it names the trace in the store and in every
// output, so it must be short and valid UTF-8.
std::string bad_id(std::string_view id) {
    constexpr std::size_t kLongest = 256;
    if (id.size() > kLongest)
        return "trace id " + shown(id) + " is longer than " + std::to_string(kLongest) + " bytes";
    if (!valid_utf8(id)) return "trace id " + shown(id) + " is not valid UTF-8";
    return {};
}

// Days from 1970-01-01 to a proleptic Gregorian date (Howard Hinnant's algorithm).
long days_from_civil(long y, unsigned m, unsigned d) {
    y -= m <= 2;
    const long era = (y >= 0 ? y : y - 399) / 400;
    const unsigned yoe = static_cast<unsigned>(y - era * 400);
    const unsigned doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
    const unsigned doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
    return era * 146097 + static_cast<long>(doe) - 719468;
}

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

// Runs f for one row or point; with a skip sink, a ParseError from it is recorded there and
// the row is left out, otherwise it propagates.
template <class F>
void guarded(std::vector<ParseError>* skipped, F&& f) {
    try {
        f();
    } catch (const ParseError& e) {
        if (!skipped) throw;
        skipped->push_back(e);
    }
}

// A CSV file with a header row: columns by name, then rows with their line numbers.
class CsvReader {
  public:
    CsvReader(const std::string& path, std::vector<ParseError>* skipped)
        : m_path(path), m_in(path), m_skipped(skipped) {
        if (!m_in) throw ParseError(path, 0, "cannot open file");
        std::string line;
        if (!std::getline(m_in, line)) throw ParseError(path, 1, "empty file");
        if (line.starts_with("\xEF\xBB\xBF")) line.erase(0, 3);  // a UTF-8 byte order mark
        m_header = split_csv(line);
    }
    // The column's index, or npos when the header lacks it.
    std::size_t optional_column(const std::string& name) const {
        const auto it = std::find(m_header.begin(), m_header.end(), name);
        return it == m_header.end() ? std::string::npos
                                    : static_cast<std::size_t>(it - m_header.begin());
    }
    std::size_t column(const std::string& name) const {
        const auto it = std::find(m_header.begin(), m_header.end(), name);
        if (it == m_header.end())
            throw ParseError(m_path, 1, "no column " + shown(name) + " in the header");
        return static_cast<std::size_t>(it - m_header.begin());
    }
    // Calls f(fields) for every non-blank row. A row with the wrong number of fields, or one
    // f rejects with fail(), stops the read, or is skipped with a sink.
    template <class F>
    void rows(F&& f) {
        std::vector<std::string> fields;
        while (std::getline(m_in, m_line)) {
            ++m_number;
            if (m_line.find_first_not_of(" \t\r") == std::string::npos) continue;
            guarded(m_skipped, [&] {
                fields = split_csv(m_line);
                if (fields.size() != m_header.size())
                    fail("expected " + std::to_string(m_header.size()) + " fields");
                f(fields);
            });
        }
    }
    std::size_t line() const { return m_number; }
    [[noreturn]] void fail(const std::string& what) const {
        throw ParseError(m_path, m_number, what + " in row: " + shown(m_line));
    }

  private:
    std::string m_path;
    std::ifstream m_in;
    std::vector<ParseError>* m_skipped;
    std::vector<std::string> m_header;
    std::string m_line;
    std::size_t m_number = 1;
};

pugi::xml_document load_xml(const std::string& path, std::string& text) {
    text = read_maybe_gzipped(path);
    pugi::xml_document doc;
    const auto r = doc.load_buffer(text.data(), text.size());
    if (!r)
        throw ParseError(path, line_at_offset(text, r.offset),
                         std::string("malformed XML: ") + r.description());
    return doc;
}

}  // namespace

bool parse_time(std::string_view s, double& seconds) {
    if (parse_number(s, seconds)) return true;
    // YYYY-MM-DD[T ]hh:mm:ss[.fff][Z|+hh:mm|-hh:mm]
    auto num = [&](std::size_t at, std::size_t len, int& v) {
        if (at + len > s.size()) return false;
        auto [p, ec] = std::from_chars(s.data() + at, s.data() + at + len, v);
        return ec == std::errc() && p == s.data() + at + len;
    };
    int y, mo, d, h, mi, se;
    if (s.size() < 19 || s[4] != '-' || s[7] != '-' || (s[10] != 'T' && s[10] != ' ') ||
        s[13] != ':' || s[16] != ':' || !num(0, 4, y) || !num(5, 2, mo) || !num(8, 2, d) ||
        !num(11, 2, h) || !num(14, 2, mi) || !num(17, 2, se) || mo < 1 || mo > 12 || d < 1 ||
        d > 31 || h > 23 || mi > 59 || se > 60)
        return false;
    double t = static_cast<double>(
                   days_from_civil(y, static_cast<unsigned>(mo), static_cast<unsigned>(d))) *
                   86400 +
               h * 3600 + mi * 60 + se;
    std::size_t i = 19;
    if (i < s.size() && s[i] == '.') {
        std::size_t j = i + 1;
        while (j < s.size() && s[j] >= '0' && s[j] <= '9') ++j;
        double frac = 0;
        if (!parse_number(std::string("0") + std::string(s.substr(i, j - i)), frac)) return false;
        t += frac, i = j;
    }
    if (i < s.size() && s[i] == 'Z')
        ++i;
    else if (i < s.size() && (s[i] == '+' || s[i] == '-')) {
        int oh, om;
        if (!num(i + 1, 2, oh) || s.size() < i + 6 || s[i + 3] != ':' || !num(i + 4, 2, om))
            return false;
        t -= (s[i] == '+' ? 1 : -1) * (oh * 3600 + om * 60);
        i += 6;
    }
    if (i != s.size()) return false;
    seconds = t;
    return true;
}

void read_csv_fixes(const std::string& path, const CsvColumns& c, std::vector<ParseError>* skipped,
                    const CsvFixSink& on_fix) {
    CsvReader csv(path, skipped);
    const auto ci = csv.column(c.id), ct = csv.column(c.time), cla = csv.column(c.lat),
               clo = csv.column(c.lon), cs = csv.optional_column(c.speed),
               ch = csv.optional_column(c.heading);
    csv.rows([&](const std::vector<std::string>& f) {
        graph::GpsPoint p;
        if (!parse_time(f[ct], p.t))
            csv.fail("time " + shown(f[ct]) + " is neither ISO 8601 nor Unix seconds");
        if (!parse_number(f[cla], p.lat)) csv.fail("lat " + shown(f[cla]) + " is not a latitude");
        if (!parse_number(f[clo], p.lon)) csv.fail("lon " + shown(f[clo]) + " is not a longitude");
        if (cs != std::string::npos && !f[cs].empty() && !parse_number(f[cs], p.speed))
            csv.fail("speed " + shown(f[cs]) + " is not a number");
        if (ch != std::string::npos && !f[ch].empty() && !parse_number(f[ch], p.heading))
            csv.fail("heading " + shown(f[ch]) + " is not a number");
        if (const auto bad = bad_fix(p, true); !bad.empty()) csv.fail(bad);
        if (const auto bad = bad_id(f[ci]); !bad.empty()) csv.fail(bad);
        on_fix(f[ci], p, csv.line());
    });
}

std::vector<Trace> read_csv_traces(const std::string& path, const CsvColumns& c,
                                   std::vector<ParseError>* skipped) {
    struct Rows {
        Trace trace;
        std::vector<std::size_t> lines;  // of each point
    };
    std::map<std::string, Rows> by_id;
    std::vector<std::string> order;
    const Rows* previous = nullptr;  // the trace of the row before
    read_csv_fixes(path, c, skipped,
                   [&](const std::string& id, const graph::GpsPoint& p, std::size_t line) {
                       auto [it, inserted] = by_id.try_emplace(id);
                       Rows& rows = it->second;
                       if (inserted) {
                           rows.trace.id = id, rows.trace.line = line, order.push_back(id);
                       } else if (previous != &rows && !rows.trace.resumed_line) {
                           rows.trace.resumed_line = line;
                       }
                       rows.trace.points.push_back(p);
                       rows.lines.push_back(line);
                       previous = &rows;
                   });
    std::vector<Trace> out;
    for (const auto& id : order) {
        Rows& rows = by_id[id];
        std::vector<std::size_t> k(rows.lines.size());
        for (std::size_t i = 0; i < k.size(); ++i) k[i] = i;
        const auto& pts = rows.trace.points;
        std::stable_sort(k.begin(), k.end(),
                         [&](std::size_t a, std::size_t b) { return pts[a].t < pts[b].t; });
        Trace t{rows.trace.id, {}, rows.trace.line, rows.trace.resumed_line};
        std::size_t last = 0;  // the row of the point kept last
        for (std::size_t i : k) {
            if (!t.points.empty() && pts[i].t == t.points.back().t) {
                ParseError e(path, rows.lines[i],
                             "trace " + shown(id) + " repeats the time " +
                                 std::to_string(pts[i].t) + " of line " +
                                 std::to_string(rows.lines[last]));
                if (!skipped) throw e;
                skipped->push_back(e);
                continue;
            }
            t.points.push_back(pts[i]);
            last = i;
        }
        out.push_back(std::move(t));
    }
    return out;
}

std::vector<Trace> read_gpx(const std::string& path, std::vector<ParseError>* skipped) {
    std::string text;
    const auto doc = load_xml(path, text);
    const pugi::xml_node gpx = doc.child("gpx");
    if (!gpx) throw ParseError(path, 0, "no <gpx> element");
    std::vector<Trace> out;
    int k = 0;
    for (pugi::xml_node trk : gpx.children("trk")) {
        Trace t;
        t.id = trk.child_value("name");
        if (t.id.empty()) t.id = "trk" + std::to_string(k);
        ++k;
        t.line = line_at_offset(text, trk.offset_debug());
        if (const auto bad = bad_id(t.id); !bad.empty()) throw ParseError(path, t.line, bad);
        std::size_t last_line = 0;  // of the point kept last
        for (pugi::xml_node seg : trk.children("trkseg"))
            for (pugi::xml_node pt : seg.children("trkpt"))
                guarded(skipped, [&] {
                    graph::GpsPoint p;
                    const auto line = line_at_offset(text, pt.offset_debug());
                    if (!parse_number(pt.attribute("lat").value(), p.lat) ||
                        !parse_number(pt.attribute("lon").value(), p.lon))
                        throw ParseError(path, line, "<trkpt> needs numeric lat and lon");
                    if (!parse_time(pt.child_value("time"), p.t))
                        throw ParseError(
                            path, line,
                            "<trkpt> time " + shown(pt.child_value("time")) + " not understood");
                    if (const auto bad = bad_fix(p, true); !bad.empty())
                        throw ParseError(path, line, "<trkpt> " + bad);
                    if (!t.points.empty() && p.t <= t.points.back().t)
                        throw ParseError(
                            path, line,
                            std::string("<trkpt> time ") +
                                (p.t == t.points.back().t ? "repeats" : "goes back from") +
                                " the time of line " + std::to_string(last_line));
                    t.points.push_back(p);
                    last_line = line;
                });
        out.push_back(std::move(t));
    }
    return out;
}

std::vector<Trace> read_fcd(const std::string& path, std::vector<ParseError>* skipped) {
    std::string text;
    const auto doc = load_xml(path, text);
    const pugi::xml_node root = doc.child("fcd-export");
    if (!root) throw ParseError(path, 0, "no <fcd-export>: not SUMO floating car data");
    std::map<std::string, std::size_t> index;
    std::vector<Trace> out;
    auto line = [&](pugi::xml_node n) { return line_at_offset(text, n.offset_debug()); };
    auto number = [&](pugi::xml_node n, const char* name) {
        double v = 0;
        if (!parse_number(n.attribute(name).value(), v))
            throw ParseError(path, line(n),
                             std::string("<") + n.name() + "> " + name + "=" +
                                 shown(n.attribute(name).value()) + " is not a number");
        return v;
    };
    double last_time = -std::numeric_limits<double>::infinity();
    for (pugi::xml_node step : root.children("timestep"))
        guarded(skipped, [&] {
            const double t = number(step, "time");
            if (t <= last_time)
                throw ParseError(path, line(step),
                                 "<timestep> time " + std::to_string(t) +
                                     " does not follow the one before (" +
                                     std::to_string(last_time) + ")");
            last_time = t;
            for (pugi::xml_node v : step.children("vehicle"))
                guarded(skipped, [&] {
                    graph::GpsPoint p{number(v, "x"), number(v, "y"), t};
                    if (v.attribute("speed")) p.speed = number(v, "speed");
                    if (v.attribute("angle")) p.heading = number(v, "angle");
                    const std::string id = v.attribute("id").value();
                    if (auto bad = bad_fix(p, false); !bad.empty())
                        throw ParseError(path, line(v), "<vehicle> " + bad);
                    if (auto bad = bad_id(id); !bad.empty()) throw ParseError(path, line(v), bad);
                    auto [it, inserted] = index.try_emplace(id, out.size());
                    if (inserted) out.push_back({id, {}, line(v)});
                    auto& points = out[it->second].points;
                    if (!points.empty() && points.back().t == t)
                        throw ParseError(
                            path, line(v),
                            "vehicle " + shown(id) + " appears twice in one <timestep>");
                    points.push_back(p);
                });
        });
    return out;
}

std::vector<Trace> read_porto_csv(const std::string& path, std::vector<ParseError>* skipped) {
    CsvReader csv(path, skipped);
    const auto c_id = csv.column("TRIP_ID"), c_time = csv.column("TIMESTAMP"),
               c_poly = csv.column("POLYLINE");
    std::vector<Trace> trips;
    csv.rows([&](const std::vector<std::string>& f) {
        auto bad = [&](const std::string& what) { csv.fail(what); };
        if (const auto wrong = bad_id(f[c_id]); !wrong.empty()) bad(wrong);
        Trace trip{f[c_id], {}, csv.line()};
        double t0 = 0;
        if (!parse_number(f[c_time], t0)) bad("TIMESTAMP " + shown(f[c_time]) + " is not a number");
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
                bad("POLYLINE has " + shown(std::string_view(&poly[i], 1)));
            }
        }
        if (v.size() % 2) bad("POLYLINE has an odd number of coordinates");
        for (std::size_t k = 0; k + 1 < v.size(); k += 2) {
            const graph::GpsPoint p{v[k], v[k + 1], t0 + 15.0 * static_cast<double>(k / 2)};
            if (const auto wrong = bad_fix(p, true); !wrong.empty())
                bad("POLYLINE point " + std::to_string(k / 2) + ": " + wrong);
            trip.points.push_back(p);
        }
        trips.push_back(std::move(trip));
    });
    return trips;
}

}  // namespace routepref::importers
