// The Truth of a simulated cell, for the sequencer's reports.
#pragma once

#include <memory>

#include "lib/ports/truth.hpp"
#include "lib/sim/world.hpp"

namespace parapick::drivers {

class SimTruth final : public ports::Truth {
 public:
  explicit SimTruth(std::shared_ptr<const sim::SimWorld> world) : world_(std::move(world)) {}
  std::optional<geometry::Pose> cam_T_marker(const std::string& object) override {
    const auto o = world_->object(object);
    if (!o) return std::nullopt;
    return world_->true_base_T_cam().inverse() * o->base_T_marker;
  }
  std::optional<geometry::Pose> base_T_marker(const std::string& object) override {
    const auto o = world_->object(object);
    if (!o) return std::nullopt;
    return o->base_T_marker;
  }

 private:
  std::shared_ptr<const sim::SimWorld> world_;
};

}  // namespace parapick::drivers
