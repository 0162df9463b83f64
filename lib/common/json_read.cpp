#include "lib/common/json_read.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cstdlib>

namespace parapick::common {

namespace {
constexpr std::size_t kMaxDepth = 32;
}

bool JsonReader::fail(const char* expected) {
  if (!failed_) error_ = fmt::format("at byte {}: {} expected", p_, expected);
  failed_ = true;
  return false;
}

void JsonReader::skip_ws() {
  while (p_ < s_.size() && (s_[p_] == ' ' || s_[p_] == '\t' || s_[p_] == '\n' || s_[p_] == '\r'))
    ++p_;
}

bool JsonReader::parse(std::string_view line) {
  s_ = line;
  p_ = 0;
  pool_.clear();
  decoded_.clear();
  error_.clear();
  failed_ = false;
  pool_.emplace_back();
  skip_ws();
  value(0);
  if (failed_) return false;
  skip_ws();
  if (p_ != s_.size()) return fail("end of line");
  return true;
}

std::string_view JsonReader::string() {
  // s_[p_] == '"'
  const std::size_t start = ++p_;
  bool escaped = false;
  while (p_ < s_.size() && s_[p_] != '"') {
    if (static_cast<unsigned char>(s_[p_]) < 0x20) {
      fail("a closing quote");
      return {};
    }
    if (s_[p_] == '\\') {
      escaped = true;
      ++p_;
    }
    ++p_;
  }
  if (p_ >= s_.size()) {
    fail("a closing quote");
    return {};
  }
  const std::string_view raw = s_.substr(start, p_ - start);
  ++p_;
  if (!escaped) return raw;
  std::string out;
  out.reserve(raw.size());
  for (std::size_t i = 0; i < raw.size(); ++i) {
    if (raw[i] != '\\') {
      out += raw[i];
      continue;
    }
    const char c = raw[++i];
    switch (c) {
      case 'n':
        out += '\n';
        break;
      case 't':
        out += '\t';
        break;
      case 'r':
        out += '\r';
        break;
      case 'b':
        out += '\b';
        break;
      case 'f':
        out += '\f';
        break;
      case 'u': {
        if (i + 4 >= raw.size()) {
          fail("four hex digits");
          return {};
        }
        unsigned cp = 0;
        const auto r = std::from_chars(raw.data() + i + 1, raw.data() + i + 5, cp, 16);
        if (r.ptr != raw.data() + i + 5) {
          fail("four hex digits");
          return {};
        }
        i += 4;
        if (cp < 0x80)
          out += static_cast<char>(cp);
        else if (cp < 0x800) {
          out += static_cast<char>(0xC0 | (cp >> 6));
          out += static_cast<char>(0x80 | (cp & 0x3F));
        } else {
          out += static_cast<char>(0xE0 | (cp >> 12));
          out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
          out += static_cast<char>(0x80 | (cp & 0x3F));
        }
        break;
      }
      case '"':
      case '\\':
      case '/':
        out += c;
        break;
      default:
        fail("a valid escape");
        return {};
    }
  }
  decoded_.push_back(std::move(out));
  return decoded_.back();
}

std::uint32_t JsonReader::value(std::size_t depth) {
  const auto index = static_cast<std::uint32_t>(pool_.size() - 1);  // the caller reserved it
  if (depth > kMaxDepth) return fail("less nesting"), index;
  if (p_ >= s_.size()) return fail("a value"), index;
  const char c = s_[p_];
  auto v = [this, index]() -> Value& { return pool_[index]; };
  if (c == '{' || c == '[') {
    const bool obj = c == '{';
    v().type = obj ? Type::object : Type::array;
    ++p_;
    skip_ws();
    std::uint32_t prev = 0;
    if (p_ < s_.size() && s_[p_] == (obj ? '}' : ']')) {
      ++p_;
      return index;
    }
    while (true) {
      std::string_view key;
      if (obj) {
        if (p_ >= s_.size() || s_[p_] != '"') return fail("a key"), index;
        key = string();
        if (failed_) return index;
        skip_ws();
        if (p_ >= s_.size() || s_[p_] != ':') return fail("':'"), index;
        ++p_;
        skip_ws();
      }
      pool_.emplace_back();
      const auto child = static_cast<std::uint32_t>(pool_.size() - 1);
      value(depth + 1);
      if (failed_) return index;
      if (obj) pool_[child].key = key;
      if (prev)
        pool_[prev].next = child;
      else
        v().first = child;
      prev = child;
      ++v().count;
      skip_ws();
      if (p_ < s_.size() && s_[p_] == ',') {
        ++p_;
        skip_ws();
        continue;
      }
      if (p_ < s_.size() && s_[p_] == (obj ? '}' : ']')) {
        ++p_;
        return index;
      }
      return fail(obj ? "',' or '}'" : "',' or ']'"), index;
    }
  }
  if (c == '"') {
    const auto text = string();
    v().type = Type::string;
    v().text = text;
    return index;
  }
  if (c == 't' && s_.compare(p_, 4, "true") == 0) {
    p_ += 4;
    v().type = Type::boolean;
    v().boolean = true;
    return index;
  }
  if (c == 'f' && s_.compare(p_, 5, "false") == 0) {
    p_ += 5;
    v().type = Type::boolean;
    return index;
  }
  if (c == 'n' && s_.compare(p_, 4, "null") == 0) {
    p_ += 4;
    return index;
  }
  // JSON's number grammar, checked here; the conversion waits until a caller asks (number()):
  // most numbers of a log line are never read.
  const std::size_t start = p_;
  auto digits = [&] {
    const std::size_t from = p_;
    while (p_ < s_.size() && s_[p_] >= '0' && s_[p_] <= '9') ++p_;
    return p_ > from;
  };
  if (p_ < s_.size() && s_[p_] == '-') ++p_;
  if (p_ < s_.size() && s_[p_] == '0')
    ++p_;
  else if (!digits())
    return fail("a value"), index;
  if (p_ < s_.size() && s_[p_] == '.') {
    ++p_;
    if (!digits()) return fail("digits after '.'"), index;
  }
  if (p_ < s_.size() && (s_[p_] == 'e' || s_[p_] == 'E')) {
    ++p_;
    if (p_ < s_.size() && (s_[p_] == '+' || s_[p_] == '-')) ++p_;
    if (!digits()) return fail("an exponent"), index;
  }
  v().type = Type::number;
  v().text = s_.substr(start, p_ - start);
  return index;
}

double JsonReader::number(const Value& v) {
  if (v.type != Type::number) return 0.0;
  double d = 0.0;
  std::from_chars(v.text.data(), v.text.data() + v.text.size(),
                  d);  // the grammar was checked when parsed
  return d;
}

const JsonReader::Value* JsonReader::find(const Value& object, std::string_view key) const {
  if (object.type != Type::object) return nullptr;
  for (std::uint32_t i = object.count ? object.first : 0, n = 0; n < object.count;
       ++n, i = pool_[i].next)
    if (pool_[i].key == key) return &pool_[i];
  return nullptr;
}

const JsonReader::Value* JsonReader::at(const Value& array, std::uint32_t k) const {
  if (array.type != Type::array || k >= array.count) return nullptr;
  std::uint32_t i = array.first;
  for (std::uint32_t n = 0; n < k; ++n) i = pool_[i].next;
  return &pool_[i];
}

const JsonReader::Value* JsonReader::member(const Value& object, std::uint32_t k) const {
  if (object.type != Type::object || k >= object.count) return nullptr;
  std::uint32_t i = object.first;
  for (std::uint32_t n = 0; n < k; ++n) i = pool_[i].next;
  return &pool_[i];
}

}  // namespace parapick::common
