#pragma once
// Dense indices are not ids: an EdgeIndex is a position in [0, num_edges), an external id is
// the string the network file uses. Distinct index types make a mix-up a compile error.
#include <compare>
#include <cstdint>
#include <functional>
#include <limits>

namespace routepref::graph {

template <class Tag>
class Index {
  public:
    using value_type = std::uint32_t;
    static constexpr value_type kInvalid = std::numeric_limits<value_type>::max();

    constexpr Index() = default;
    constexpr explicit Index(value_type value) : m_value(value) {}
    constexpr value_type value() const { return m_value; }
    constexpr bool valid() const { return m_value != kInvalid; }
    constexpr auto operator<=>(const Index&) const = default;

  private:
    value_type m_value = kInvalid;
};

using EdgeIndex = Index<struct EdgeTag>;
using TransitionIndex = Index<struct TransitionTag>;
using JunctionIndex = Index<struct JunctionTag>;

}  // namespace routepref::graph

template <class Tag>
struct std::hash<routepref::graph::Index<Tag>> {
    std::size_t operator()(routepref::graph::Index<Tag> i) const noexcept {
        return std::hash<std::uint32_t>{}(i.value());
    }
};
