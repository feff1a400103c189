#pragma once
// One error type for bad input, thrown once and reported at the top, and a sink for
// recoverable problems (each warning names the object, the bad value and the fallback).
#include <algorithm>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

namespace routepref::importers {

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
