#include "lib/common/json.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

namespace parapick::common {

Json Json::array(std::initializer_list<double> xs) {
  Array a;
  for (double x : xs) a.emplace_back(x);
  return Json(std::move(a));
}

Json& Json::set(const std::string& key, Json value) {
  auto* o = std::get_if<Object>(&v_);
  if (!o) throw std::logic_error("Json::set on a non-object");
  for (auto& [k, v] : *o)
    if (k == key) {
      v = std::move(value);
      return *this;
    }
  o->emplace_back(key, std::move(value));
  return *this;
}

Json& Json::push(Json value) {
  auto* a = std::get_if<Array>(&v_);
  if (!a) throw std::logic_error("Json::push on a non-array");
  a->push_back(std::move(value));
  return *this;
}

std::string json_escape(const std::string& s) {
  std::string out;
  out.reserve(s.size() + 2);
  for (unsigned char c : s) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (c < 0x20)
          out += fmt::format("\\u{:04x}", c);
        else
          out += static_cast<char>(c);
    }
  }
  return out;
}

void Json::write(std::string& out, int indent, int level) const {
  auto newline = [&](int lvl) {
    if (indent >= 0) {
      out += '\n';
      out.append(static_cast<std::size_t>(indent) * static_cast<std::size_t>(lvl), ' ');
    }
  };
  if (std::holds_alternative<std::nullptr_t>(v_)) {
    out += "null";
  } else if (const bool* b = std::get_if<bool>(&v_)) {
    out += *b ? "true" : "false";
  } else if (const double* d = std::get_if<double>(&v_)) {
    if (!std::isfinite(*d))
      out += "null";
    else if (*d == std::floor(*d) && std::abs(*d) < 1e15)
      out += fmt::format("{}", static_cast<std::int64_t>(*d));
    else
      out += fmt::format("{}", *d);  // shortest round-trip form
  } else if (const std::string* s = std::get_if<std::string>(&v_)) {
    out += '"' + json_escape(*s) + '"';
  } else if (const Array* a = std::get_if<Array>(&v_)) {
    // Arrays of numbers stay on one line: corners and matrices read better that way.
    bool flat = true;
    for (const auto& e : *a)
      flat = flat &&
             (std::holds_alternative<double>(e.v_) || std::holds_alternative<std::nullptr_t>(e.v_));
    out += '[';
    for (std::size_t i = 0; i < a->size(); ++i) {
      if (i) out += flat && indent >= 0 ? ", " : ",";
      if (!flat) newline(level + 1);
      (*a)[i].write(out, indent, level + 1);
    }
    if (!flat && !a->empty()) newline(level);
    out += ']';
  } else if (const Object* o = std::get_if<Object>(&v_)) {
    out += '{';
    for (std::size_t i = 0; i < o->size(); ++i) {
      if (i) out += ',';
      newline(level + 1);
      out += '"' + json_escape((*o)[i].first) + (indent >= 0 ? "\": " : "\":");
      (*o)[i].second.write(out, indent, level + 1);
    }
    if (!o->empty()) newline(level);
    out += '}';
  }
}

std::string Json::dump(int indent) const {
  std::string out;
  write(out, indent, 0);
  return out;
}

}  // namespace parapick::common
