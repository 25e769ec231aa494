#pragma once
// Named choices of an enum: one table of (value, name) per enum gives its to_string, its parsing and the
// list of names for error messages and command-line help, so a choice is spelled in one place.
//
//   enum class Guide { kLine, kFrontEnd };
//   inline constexpr Choices<Guide, 2> kGuides{{{Guide::kLine, "line"}, {Guide::kFrontEnd, "frontend"}}};
//   kGuides.name(Guide::kLine) == "line"; kGuides.parse("frontend", "guide") == Guide::kFrontEnd

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

#include "sarbench/core/error.hpp"

namespace sarbench {

template <class E, std::size_t N>
struct Choices {
  struct Entry {
    E value;
    const char* name;
  };
  std::array<Entry, N> entries;

  /// The name of v ("?" for a value outside the table, which a cast could make).
  constexpr const char* name(E v) const {
    for (const Entry& e : entries)
      if (e.value == v) return e.name;
    return "?";
  }
  constexpr std::optional<E> find(std::string_view s) const {
    for (const Entry& e : entries)
      if (s == e.name) return e.value;
    return std::nullopt;
  }
  /// "a, b or c".
  std::string list() const {
    std::string out;
    for (std::size_t i = 0; i < N; ++i)
      out += std::string(i == 0 ? "" : i + 1 == N ? " or " : ", ") + entries[i].name;
    return out;
  }
  /// The value named s; otherwise throws Error(where, "expected a, b or c, got 'x'") (UsageError for an
  /// option, InputError for a field of a file).
  template <class Error = UsageError>
  E parse(std::string_view s, const std::string& where) const {
    if (const auto v = find(s)) return *v;
    throw Error(where, "expected " + list() + ", got '" + std::string(s) + "'");
  }
};

}  // namespace sarbench
