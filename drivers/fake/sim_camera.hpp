// The simulated camera: the Camera port on a simulated cell. Each frame is rendered from the true
// camera pose at the moment it is asked for; exposure time is "now", so frame_after() holds.
#pragma once

#include <memory>

#include "lib/ports/camera.hpp"
#include "lib/sim/world.hpp"

namespace parapick::drivers {

class SimCamera final : public ports::Camera {
 public:
  explicit SimCamera(std::shared_ptr<const sim::SimWorld> world) : world_(std::move(world)) {}

  ports::Frame frame_after(std::chrono::steady_clock::time_point after,
                           std::chrono::milliseconds deadline) override;

  /// The renderer's truth for the last frame (markers' true corners and poses).
  const sim::Rendered& last() const { return last_; }
  int frames() const { return frames_; }  ///< frames sent so far

 private:
  std::shared_ptr<const sim::SimWorld> world_;
  sim::Rendered last_;
  int frames_ = 0;
};

}  // namespace parapick::drivers
