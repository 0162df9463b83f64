#include "drivers/fake/sim_camera.hpp"

#include <thread>

namespace parapick::drivers {

ports::Frame SimCamera::frame_after(std::chrono::steady_clock::time_point after,
                                    std::chrono::milliseconds deadline) {
  const auto now = std::chrono::steady_clock::now();
  if (after > now + deadline)
    throw ports::CameraError("simulated camera: no frame before the deadline");
  if (after > now) std::this_thread::sleep_until(after);
  last_ = world_->render();
  ++frames_;
  return {last_.bgr, std::chrono::steady_clock::now()};
}

}  // namespace parapick::drivers
