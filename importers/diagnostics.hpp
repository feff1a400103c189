#pragma once
// One error type for bad input, thrown once and reported at the top, and a sink for
// recoverable problems (each warning names the object, the bad value and the fallback).
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace routepref::importers {

// True when the bytes are well-formed UTF-8 (no overlongs, surrogates or code points past
// U+10FFFF): what the store's JSON and every output format need.
inline bool valid_utf8(std::string_view s) {
    for (std::size_t i = 0; i < s.size();) {
        const auto c = static_cast<unsigned char>(s[i]);
        std::size_t n = c < 0x80           ? 1
                        : (c >> 5) == 0x6  ? 2
                        : (c >> 4) == 0xE  ? 3
                        : (c >> 3) == 0x1E ? 4
                                           : 0;
        if (n == 0 || i + n > s.size()) return false;
        std::uint32_t cp = n == 1 ? c : c & (0x7F >> n);
        for (std::size_t k = 1; k < n; ++k) {
            const auto d = static_cast<unsigned char>(s[i + k]);
            if ((d >> 6) != 0x2) return false;
            cp = (cp << 6) | (d & 0x3F);
        }
        static constexpr std::uint32_t kLeast[] = {0, 0, 0x80, 0x800, 0x10000};
        if (cp < kLeast[n] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return false;
        i += n;
    }
    return true;
}

// At most `max` bytes of s, bytes that are not printable ASCII as \xNN, then "... (N bytes)"
// when s was longer: a message stays short and valid UTF-8 whatever a file held.
inline std::string escaped(std::string_view s, std::size_t max) {
    std::string out;
    for (std::size_t i = 0; i < std::min(s.size(), max); ++i) {
        const auto c = static_cast<unsigned char>(s[i]);
        if (c >= 0x20 && c < 0x7F) {
            out += static_cast<char>(c);
        } else {
            static constexpr char kHex[] = "0123456789abcdef";
            out.append("\\x").append(1, kHex[c >> 4]).append(1, kHex[c & 0xF]);
        }
    }
    if (s.size() > max) out += "... (" + std::to_string(s.size()) + " bytes)";
    return out;
}

// A value from a file as an error message shows it: quoted, escaped, at most 60 bytes.
inline std::string shown(std::string_view s) {
    const std::string e = escaped(s, 60);
    const auto tail = e.rfind("... (");
    return s.size() > 60 ? "'" + e.substr(0, tail) + "'" + e.substr(tail) : "'" + e + "'";
}

// The 1-based line of a byte offset into a text (pugixml reports offsets); 0 when the offset
// is unknown (negative).
inline std::size_t line_at_offset(const std::string& text, std::ptrdiff_t offset) {
    if (offset < 0) return 0;
    const auto end =
        text.begin() + std::min<std::ptrdiff_t>(offset, static_cast<std::ptrdiff_t>(text.size()));
    return static_cast<std::size_t>(std::count(text.begin(), end, '\n')) + 1;
}

// "FILE:LINE: what is wrong". line 0 means the problem is not tied to one line.
class ParseError : public std::runtime_error {
  public:
    ParseError(const std::string& file, std::size_t line, const std::string& what)
        : std::runtime_error(message(file, line, what)), m_file(file), m_line(line) {}
    const std::string& file() const { return m_file; }
    std::size_t line() const { return m_line; }

  private:
    static std::string message(const std::string& file, std::size_t line, const std::string& what) {
        std::string m = file;
        if (line) m.append(":").append(std::to_string(line));
        return m.append(": ").append(what);
    }
    std::string m_file;
    std::size_t m_line;
};

class Diagnostics {
  public:
    void warn(std::string message) {
        ++m_count;
        if (m_messages.size() < kKept) m_messages.push_back(std::move(message));
    }
    std::size_t warning_count() const { return m_count; }
    // The first warnings (at most kKept), in the order they happened.
    const std::vector<std::string>& messages() const { return m_messages; }

    static constexpr std::size_t kKept = 50;

  private:
    std::size_t m_count = 0;
    std::vector<std::string> m_messages;
};

}  // namespace routepref::importers
