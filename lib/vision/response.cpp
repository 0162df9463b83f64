#include "lib/vision/response.hpp"

#include <fmt/format.h>
#include <algorithm>
#include <cmath>

namespace parapick::vision {

namespace {

// IEC 61966-2-1 on 0..1: a linear toe below 0.0031308 (0.04045 encoded), a 2.4 power above it.
double srgb_decode(double v) {
  return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
}
double srgb_encode(double v) {
  return v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055;
}

}  // namespace

double Response::to_linear(double encoded) const {
  const double v = std::clamp(encoded / 255.0, 0.0, 1.0);
  switch (kind) {
    case Kind::linear:
      return 255.0 * v;
    case Kind::srgb:
      return 255.0 * srgb_decode(v);
    case Kind::gamma:
      return 255.0 * std::pow(v, gamma);
  }
  return 255.0 * v;
}

double Response::to_encoded(double linear) const {
  const double v = std::clamp(linear / 255.0, 0.0, 1.0);
  switch (kind) {
    case Kind::linear:
      return 255.0 * v;
    case Kind::srgb:
      return 255.0 * srgb_encode(v);
    case Kind::gamma:
      return 255.0 * std::pow(v, 1.0 / gamma);
  }
  return 255.0 * v;
}

std::array<float, 256> Response::linear_table() const {
  std::array<float, 256> t{};
  for (int i = 0; i < 256; ++i) t[static_cast<std::size_t>(i)] = static_cast<float>(to_linear(i));
  return t;
}

std::string Response::describe() const {
  switch (kind) {
    case Kind::linear:
      return "linear";
    case Kind::srgb:
      return "srgb";
    case Kind::gamma:
      return fmt::format("gamma {:.2f}", gamma);
  }
  return "linear";
}

}  // namespace parapick::vision
