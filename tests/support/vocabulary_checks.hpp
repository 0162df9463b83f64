// What every wire vocabulary (lib/common/vocabulary.hpp) is held to: the strings written out here
// by hand, so that renaming an enumerator cannot change a log, a state file or the protocol; every
// enumerator has a string and round-trips; a string outside the table is std::nullopt.
#pragma once

#include <gtest/gtest.h>

#include <cctype>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "lib/common/vocabulary.hpp"

namespace parapick::testing {

/// `from_string`: the vocabulary's parser (e.g. cell::event_kind_from_string); to_string is found
/// by argument-dependent lookup, as callers find it. The enumerators must be 0 .. N-1.
template <class E, std::size_t N, class FromString>
void expect_wire_strings(const common::Vocabulary<E, N>& table,
                         const std::vector<std::pair<E, std::string_view>>& pinned,
                         FromString from_string) {
  ASSERT_EQ(pinned.size(), table.entries.size())
      << "an enumerator was added or dropped: pin its string here";
  for (const auto& [e, text] : pinned) {
    EXPECT_EQ(to_string(e), text);
    EXPECT_TRUE(from_string(text) == e) << text;
    std::string upper(text);
    for (char& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    EXPECT_FALSE(from_string(upper)) << upper;
    EXPECT_FALSE(from_string(std::string(text) + " ")) << text;
  }
  for (std::size_t i = 0; i < N; ++i) {
    const E e = static_cast<E>(i);
    EXPECT_NE(to_string(e), "?") << "enumerator " << i << " has no string";
    EXPECT_TRUE(from_string(to_string(e)) == e) << to_string(e);
  }
  EXPECT_EQ(to_string(static_cast<E>(N)), "?");
  EXPECT_FALSE(from_string(""));
  EXPECT_FALSE(from_string("no_such_word"));
}

}  // namespace parapick::testing
