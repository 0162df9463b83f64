// A small JSON value for writing machine-readable output (detect --json, render --truth).
//
// Objects keep insertion order so that output reads in the order it was built. Non-finite numbers
// are written as null (JSON has no NaN). Not thread-safe for concurrent mutation.
#pragma once

#include <cstdint>
#include <initializer_list>
#include <map>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace parapick::common {

class Json {
 public:
  using Array = std::vector<Json>;
  using Object = std::vector<std::pair<std::string, Json>>;

  Json() = default;  // null
  Json(std::nullptr_t) {}
  Json(bool b) : v_(b) {}
  Json(int i) : v_(static_cast<double>(i)) {}
  Json(std::int64_t i) : v_(static_cast<double>(i)) {}
  Json(double d) : v_(d) {}
  Json(const char* s) : v_(std::string(s)) {}
  Json(std::string s) : v_(std::move(s)) {}
  Json(Array a) : v_(std::move(a)) {}

  static Json object() { return Json(Object{}); }
  static Json array() { return Json(Array{}); }
  static Json array(std::initializer_list<double> xs);

  /// Adds or replaces a member (the value must be an object).
  Json& set(const std::string& key, Json value);
  /// Appends an element (the value must be an array).
  Json& push(Json value);

  /// indent < 0: one line; otherwise pretty-printed with that many spaces per level.
  std::string dump(int indent = -1) const;

 private:
  explicit Json(Object o) : v_(std::move(o)) {}
  void write(std::string& out, int indent, int level) const;
  std::variant<std::nullptr_t, bool, double, std::string, Array, Object> v_ = nullptr;
};

std::string json_escape(const std::string& s);

}  // namespace parapick::common
