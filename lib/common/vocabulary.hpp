// A closed vocabulary of a file format or a protocol: each enumerator and the one string it is
// written as. The strings are the wire and log form; the tables live next to their schemas.
// Header-only and constexpr, so a reader of the format (the review) needs no more than the header.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string_view>
#include <utility>

namespace parapick::common {

template <class E, std::size_t N>
struct Vocabulary {
  std::array<std::pair<E, std::string_view>, N> entries;

  /// The enumerator's string; "?" for a value outside the table (a cast, never a named one).
  constexpr std::string_view name(E e) const {
    for (const auto& [value, text] : entries)
      if (value == e) return text;
    return "?";
  }
  /// std::nullopt for a string outside the table: data from another version or a foreign writer.
  constexpr std::optional<E> find(std::string_view s) const {
    for (const auto& [value, text] : entries)
      if (text == s) return value;
    return std::nullopt;
  }
};

}  // namespace parapick::common
