// The camera's tone response: how the light a pixel gathered becomes the 8-bit value it reports.
//
// A sensor's pixels are linear in light; a UVC webcam then encodes them with a tone curve (sRGB,
// roughly gamma 2.2) before it sends the frame. Optics blur in light, so a blurred edge is a
// linear mix of the two sides only after the encoding is undone. The detector locates an edge by
// the area of its normalised profile, which is exact for a linear mix: it decodes every grey level
// it integrates through linear_table() first. Thresholds on colour and brightness stay on the
// encoded values, where the job file's colour ranges were measured.
//
// Levels: "encoded" is what the frame holds, 0..255; "linear" is relative light on the same
// 0..255 scale (255 = the brightest level the camera encodes). Thread-safe: a value type.
#pragma once

#include <array>
#include <string>

namespace parapick::vision {

struct Response {
  enum class Kind { linear, srgb, gamma };
  Kind kind = Kind::srgb;  ///< what UVC webcams deliver
  double gamma = 2.2;      ///< used by Kind::gamma: encoded = linear^(1/gamma), 1.0..3.0

  static Response linear() { return {Kind::linear, 1.0}; }
  static Response srgb() { return {Kind::srgb, 2.2}; }
  static Response power(double g) { return {Kind::gamma, g}; }

  /// Encoded level (0..255, fractions allowed) to linear light (0..255).
  double to_linear(double encoded) const;
  /// Linear light (0..255) to the encoded level (0..255, not rounded; clamped to the range).
  double to_encoded(double linear) const;
  /// to_linear() of every 8-bit level: the detector's table.
  std::array<float, 256> linear_table() const;

  /// "linear", "srgb" or "gamma 2.20": for messages and logs.
  std::string describe() const;
  bool operator==(const Response&) const = default;
};

}  // namespace parapick::vision
