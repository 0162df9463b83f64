// Checked access to a YAML document, private to lib/config: every read knows its file, its key path
// and its position, so that every error names them. No YAML::Node leaves lib/config.
#pragma once

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <cstdint>
#include <initializer_list>
#include <optional>
#include <string>
#include <vector>

#include "lib/config/config_error.hpp"

namespace parapick::config::detail {

// NOLINTNEXTLINE(bugprone-exception-escape): YAML::Node has no noexcept move; nor has this.
class Node {
 public:
  Node(const YAML::Node& node, std::string file, std::string path,
       YAML::Mark fallback = YAML::Mark::null_mark());

  /// Parses a whole file; throws ConfigError for a missing, unreadable or malformed file.
  static Node load_file(const std::string& file);
  /// Parses YAML held in memory; `name` stands for the file in messages.
  static Node load_text(const std::string& name, const std::string& text);

  const std::string& file() const { return file_; }
  const std::string& path() const { return path_; }
  bool is_map() const { return node_.IsMap(); }
  bool is_sequence() const { return node_.IsSequence(); }
  bool is_scalar() const { return node_.IsScalar(); }
  std::size_t size() const { return node_.size(); }

  bool has(const std::string& key) const;
  Node at(const std::string& key) const;                   ///< required member
  std::optional<Node> find(const std::string& key) const;  ///< optional member
  Node at(std::size_t index) const;                        ///< sequence element

  /// Fails for any member not in `allowed`, naming the allowed ones.
  void only_keys(std::initializer_list<const char*> allowed) const;
  void require_map() const;
  void require_sequence() const;

  std::string as_string() const;
  double as_double() const;
  int as_int() const;
  bool as_bool() const;
  /// A number within [lo, hi]; `what` describes the unit or meaning for the message.
  double number_in(double lo, double hi, const std::string& what = "") const;
  int int_in(int lo, int hi) const;
  /// A sequence of exactly n numbers.
  std::vector<double> numbers(std::size_t n) const;
  /// A sequence of numbers whose length is one of `allowed_sizes`.
  std::vector<double> numbers_any_of(std::initializer_list<std::size_t> allowed_sizes) const;
  std::string text() const;  ///< the value as written, for messages

  /// The error `fail` throws: file, line, column and key, then `message` (also for notices).
  ConfigError error(const std::string& message) const;
  [[noreturn]] void fail(const std::string& message) const;
  [[noreturn]] void fail_at_key(const std::string& relative_key, const std::string& message) const;

 private:
  YAML::Node node_;
  std::string file_;
  std::string path_;
  YAML::Mark fallback_;
};

/// A digest as the learned-state files write it: 1 to 16 hex digits, the whole string. Anything
/// else throws ConfigError naming `file` and `key`: "<damaged>: '<text>' is not a digest".
std::uint64_t hex_digest(const std::string& text, const std::string& file, const std::string& key,
                         const std::string& damaged = "damaged");

}  // namespace parapick::config::detail
