// A small, strict JSON reader for one line of a log at a time, fast enough to review a week of
// events in a second or two: values live in a pool reused from line to line, strings are views
// into the line unless they hold escapes. A line that is not exactly one JSON value is rejected
// with the byte offset and what was expected. Not thread-safe: one reader per thread.
#pragma once

#include <cstdint>
#include <deque>
#include <string>
#include <string_view>
#include <vector>

namespace parapick::common {

class JsonReader {
 public:
  enum class Type : std::uint8_t { null, boolean, number, string, array, object };
  struct Value {
    Type type = Type::null;
    bool boolean = false;
    std::string_view text;    ///< string value; a number's digits (number() converts)
    std::string_view key;     ///< object members: the key
    std::uint32_t first = 0;  ///< arrays and objects: index of the first child in the pool
    std::uint32_t count = 0;  ///< children
    std::uint32_t next = 0;   ///< the next sibling (0: none)
  };

  /// Parses `line`; the views returned stay valid until the next parse() and while `line` lives.
  /// Returns false and sets error() for anything but one well-formed JSON value.
  bool parse(std::string_view line);
  const std::string& error() const { return error_; }

  const Value& root() const { return pool_[0]; }
  /// Object member by key, or nullptr.
  const Value* find(const Value& object, std::string_view key) const;
  /// Array element i, or nullptr.
  const Value* at(const Value& array, std::uint32_t i) const;
  /// Object member i in the order written (duplicates kept), or nullptr.
  const Value* member(const Value& object, std::uint32_t i) const;
  /// A number's value (0 for anything else).
  static double number(const Value& v);

 private:
  std::uint32_t value(std::size_t depth);
  std::string_view string();
  void skip_ws();
  bool fail(const char* expected);

  std::string_view s_;
  std::size_t p_ = 0;
  std::vector<Value> pool_;
  std::deque<std::string> decoded_;
  std::string error_;
  bool failed_ = false;
};

}  // namespace parapick::common
