#include "lib/config/yaml_access.hpp"

#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

namespace parapick::config::detail {

namespace {
std::string join_path(const std::string& base, const std::string& key) {
  return base.empty() ? key : base + "." + key;
}
}  // namespace

Node::Node(const YAML::Node& node, std::string file, std::string path, YAML::Mark fallback)
    : node_(node), file_(std::move(file)), path_(std::move(path)), fallback_(fallback) {}

Node Node::load_file(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw ConfigError(file, 0, 0, "", "cannot open the file (missing or unreadable)");
  std::ostringstream text;
  text << in.rdbuf();
  return load_text(file, text.str());
}

namespace {

/// yaml-cpp keeps a repeated key and answers lookups with the first one: a second `limits:` would
/// be ignored without a word. Every mapping of the file is walked once, at load.
void refuse_repeated_keys(const YAML::Node& n, const std::string& name, const std::string& path) {
  if (n.IsMap()) {
    std::map<std::string, YAML::Mark> seen;
    for (const auto& kv : n) {
      const std::string key =
          kv.first.IsScalar() ? kv.first.Scalar() : std::string("(a non-scalar key)");
      const std::string here = join_path(path, key);
      const auto [first, fresh] = seen.emplace(key, kv.first.Mark());
      if (!fresh) {
        const YAML::Mark m = kv.first.Mark();
        throw ConfigError(name, m.line + 1, m.column + 1, here,
                          fmt::format("given twice: the first is at line {}; remove one",
                                      first->second.line + 1));
      }
      refuse_repeated_keys(kv.second, name, here);
    }
  } else if (n.IsSequence()) {
    for (std::size_t i = 0; i < n.size(); ++i)
      refuse_repeated_keys(n[i], name, fmt::format("{}[{}]", path, i));
  }
}

}  // namespace

Node Node::load_text(const std::string& name, const std::string& text) {
  try {
    YAML::Node root = YAML::Load(text);
    if (!root.IsDefined() || root.IsNull()) throw ConfigError(name, 0, 0, "", "the file is empty");
    refuse_repeated_keys(root, name, "");
    return Node(root, name, "");
  } catch (const YAML::ParserException& e) {
    throw ConfigError(name, e.mark.line + 1, e.mark.column + 1, "", "not valid YAML: " + e.msg);
  }
}

ConfigError Node::error(const std::string& message) const {
  YAML::Mark m = node_.IsDefined() ? node_.Mark() : fallback_;
  if (m.is_null()) m = fallback_;
  const int line = m.is_null() ? 0 : m.line + 1;
  const int col = m.is_null() ? 0 : m.column + 1;
  return ConfigError(file_, line, col, path_, message);
}

[[noreturn]] void Node::fail(const std::string& message) const {
  throw error(message);
}

[[noreturn]] void Node::fail_at_key(const std::string& relative_key,
                                    const std::string& message) const {
  // Walk down as far as the key exists so the position is as close as possible.
  Node n = *this;
  std::string rest = relative_key;
  std::string walked = path_;
  while (!rest.empty()) {
    const auto dot = rest.find('.');
    const std::string head = rest.substr(0, dot);
    rest = dot == std::string::npos ? "" : rest.substr(dot + 1);
    walked = join_path(walked, head);
    if (!n.is_map() || !n.has(head)) break;
    n = n.at(head);
  }
  Node(n.node_, file_, join_path(path_, relative_key),
       n.node_.IsDefined() ? n.node_.Mark() : fallback_)
      .fail(message);
}

bool Node::has(const std::string& key) const {
  return node_.IsMap() && node_[key].IsDefined();
}

Node Node::at(const std::string& key) const {
  require_map();
  const YAML::Node child = node_[key];
  if (!child.IsDefined())
    Node(node_, file_, join_path(path_, key), node_.Mark()).fail("missing: this key is required");
  return Node(child, file_, join_path(path_, key), node_.Mark());
}

std::optional<Node> Node::find(const std::string& key) const {
  require_map();
  const YAML::Node child = node_[key];
  if (!child.IsDefined() || child.IsNull()) return std::nullopt;
  return Node(child, file_, join_path(path_, key), node_.Mark());
}

Node Node::at(std::size_t index) const {
  return Node(node_[index], file_, fmt::format("{}[{}]", path_, index), node_.Mark());
}

void Node::require_map() const {
  if (!node_.IsMap()) fail(fmt::format("'{}' is not allowed: expected a mapping of keys", text()));
}

void Node::require_sequence() const {
  if (!node_.IsSequence()) fail(fmt::format("'{}' is not allowed: expected a list", text()));
}

void Node::only_keys(std::initializer_list<const char*> allowed) const {
  require_map();
  for (const auto& kv : node_) {
    const std::string key = kv.first.as<std::string>();
    bool ok = false;
    for (const char* a : allowed) ok = ok || key == a;
    if (!ok) {
      std::string list;
      for (const char* a : allowed) list += std::string(list.empty() ? "" : ", ") + a;
      Node(kv.first, file_, join_path(path_, key), node_.Mark())
          .fail("unknown key: allowed here are " + list);
    }
  }
}

std::string Node::text() const {
  if (!node_.IsDefined() || node_.IsNull()) return "null";
  if (node_.IsScalar()) return node_.Scalar();
  YAML::Emitter e;
  e << YAML::Flow << node_;
  return e.c_str();
}

std::string Node::as_string() const {
  if (!node_.IsScalar()) fail(fmt::format("'{}' is not allowed: expected a string", text()));
  return node_.Scalar();
}

double Node::as_double() const {
  if (!node_.IsScalar()) fail(fmt::format("'{}' is not allowed: expected a number", text()));
  try {
    const double v = node_.as<double>();
    if (!std::isfinite(v))
      fail(fmt::format("'{}' is not allowed: expected a finite number", text()));
    return v;
  } catch (const YAML::Exception&) {
    fail(fmt::format("'{}' is not allowed: expected a number", text()));
  }
}

int Node::as_int() const {
  const double v = as_double();
  if (v != std::floor(v) || std::abs(v) > 2e9)
    fail(fmt::format("'{}' is not allowed: expected a whole number", text()));
  return static_cast<int>(v);
}

bool Node::as_bool() const {
  try {
    if (node_.IsScalar()) return node_.as<bool>();
  } catch (const YAML::Exception&) {
  }
  fail(fmt::format("'{}' is not allowed: expected true or false", text()));
}

double Node::number_in(double lo, double hi, const std::string& what) const {
  const double v = as_double();
  if (v < lo || v > hi)
    fail(fmt::format("{} is not allowed: {} to {}{}", text(), lo, hi,
                     what.empty() ? "" : " " + what));
  return v;
}

int Node::int_in(int lo, int hi) const {
  const int v = as_int();
  if (v < lo || v > hi)
    fail(fmt::format("{} is not allowed: a whole number {} to {}", text(), lo, hi));
  return v;
}

std::vector<double> Node::numbers(std::size_t n) const {
  return numbers_any_of({n});
}

std::vector<double> Node::numbers_any_of(std::initializer_list<std::size_t> allowed_sizes) const {
  std::string sizes;
  for (auto s : allowed_sizes) sizes += (sizes.empty() ? "" : " or ") + std::to_string(s);
  if (!node_.IsSequence())
    fail(fmt::format("'{}' is not allowed: expected a list of {} numbers", text(), sizes));
  bool ok = false;
  for (auto s : allowed_sizes) ok = ok || node_.size() == s;
  if (!ok) fail(fmt::format("{} has {} values: expected {}", text(), node_.size(), sizes));
  std::vector<double> out;
  for (std::size_t i = 0; i < node_.size(); ++i) out.push_back(at(i).as_double());
  return out;
}

std::uint64_t hex_digest(const std::string& text, const std::string& file, const std::string& key,
                         const std::string& damaged) {
  if (text.empty() || text.size() > 16 ||
      text.find_first_not_of("0123456789abcdefABCDEF") != std::string::npos)
    throw ConfigError(file, 0, 0, key,
                      damaged + ": '" + text + "' is not a digest (16 hex digits)");
  return std::stoull(text, nullptr, 16);
}

}  // namespace parapick::config::detail
