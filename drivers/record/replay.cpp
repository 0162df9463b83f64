#include "drivers/record/replay.hpp"

#include <fmt/format.h>

#include <filesystem>

#include "drivers/camera/image_file.hpp"
#include "lib/cell/events.hpp"
#include "lib/cell/sequencer.hpp"

namespace parapick::record {

namespace {

using config::Interaction;

/// Today's code asked for something the recording does not have next. Deliberately not a
/// std::exception: the sequencer turns every std::exception into a halt (an unexpected error), and
/// this one must end the replay instead, past everything.
struct Diverged {
  explicit Diverged(std::string w) : text(std::move(w)) {}
  const char* what() const noexcept { return text.c_str(); }
  std::string text;
};

const char* name(Interaction::Call c) {
  switch (c) {
    case Interaction::Call::pose:
      return "a pose read";
    case Interaction::Call::move:
      return "a move";
    case Interaction::Call::gripper:
      return "the gripper";
    case Interaction::Call::frame:
      return "a frame";
  }
  return "?";
}

struct Script {
  const config::Recording& rec;
  ReplayReport& report;
  std::size_t next = 0;

  void difference(std::string what, std::string recorded, std::string today) {
    ++report.difference_count;
    if (report.differences.size() < 100)
      report.differences.push_back({next, std::move(what), std::move(recorded), std::move(today)});
  }
  const Interaction& take(Interaction::Call call) {
    if (next >= rec.interactions.size())
      throw Diverged(
          fmt::format("after interaction {}: today's code asks for {}, the recording ends there",
                      next, name(call)));
    const Interaction& i = rec.interactions[next];
    if (i.call != call)
      throw Diverged(
          fmt::format("at interaction {}: today's code asks for {}, the recording has {}", next + 1,
                      name(call), name(i.call)));
    ++next;
    report.replayed = next;
    return i;
  }
};

std::string pose_text(const geometry::Pose& p) {
  const Eigen::AngleAxisd aa(p.linear());
  const Eigen::Vector3d r = geometry::rad_to_deg(aa.angle()) * aa.axis();
  return fmt::format("t [{:.6f}, {:.6f}, {:.6f}] mm, r [{:.6f}, {:.6f}, {:.6f}] deg",
                     p.translation().x(), p.translation().y(), p.translation().z(), r.x(), r.y(),
                     r.z());
}

class ReplayRobot final : public ports::Robot {
 public:
  explicit ReplayRobot(Script& s) : s_(s) {}
  geometry::Pose base_T_tool() override { return s_.take(Interaction::Call::pose).pose; }
  void move_ptp(const geometry::Pose& target, std::chrono::milliseconds) override {
    const Interaction& i = s_.take(Interaction::Call::move);
    ++s_.report.moves;
    const double mm = (i.pose.translation() - target.translation()).norm();
    const double deg = geometry::rad_to_deg(
        geometry::rotation_angle_between(i.pose.rotation(), target.rotation()));
    // Bit for bit, give or take the last digits of a rotation round trip.
    if (mm > 1e-9 || deg > 1e-9)
      s_.difference(fmt::format("move {} ({:.4f} mm, {:.5f} deg apart)", s_.report.moves, mm, deg),
                    pose_text(i.pose), pose_text(target));
    rethrow(i);
  }
  void set_gripper(bool closed, std::chrono::milliseconds) override {
    const Interaction& i = s_.take(Interaction::Call::gripper);
    if (i.closed != closed)
      s_.difference("gripper", i.closed ? "close" : "open", closed ? "close" : "open");
    rethrow(i);
  }
  void stop() noexcept override {}
  void release() noexcept override {}
  ports::RobotStatus status() override { return {}; }

 private:
  static void rethrow(const Interaction& i) {
    if (i.error_kind)
      throw ports::RobotError(static_cast<ports::RobotError::Kind>(*i.error_kind), i.error_message);
  }
  Script& s_;
};

class ReplayCamera final : public ports::Camera {
 public:
  explicit ReplayCamera(Script& s) : s_(s) {}
  ports::Frame frame_after(std::chrono::steady_clock::time_point,
                           std::chrono::milliseconds) override {
    const Interaction& i = s_.take(Interaction::Call::frame);
    if (i.error_kind) throw ports::CameraError(i.error_message);
    ++s_.report.frames;
    return {drivers::read_frame((std::filesystem::path(s_.rec.dir) / i.file).string()),
            std::chrono::steady_clock::now()};
  }

 private:
  Script& s_;
};

class ComparingSink final : public cell::EventSink {
 public:
  explicit ComparingSink(Script& s) : s_(s) {}
  void emit(const cell::Event& e) noexcept override {
    const std::string today = cell::canonical_event_line(e);
    const std::size_t k = s_.report.events_today++;
    if (k >= s_.rec.events.size()) {
      s_.difference(fmt::format("event {} (not in the recording)", k + 1), "", today);
      return;
    }
    if (s_.rec.events[k] == today)
      ++s_.report.events_same;
    else
      s_.difference(fmt::format("event {}", k + 1), s_.rec.events[k], today);
  }

 private:
  Script& s_;
};

}  // namespace

ReplayReport replay(const config::Recording& recording, config::CellConfig cell,
                    const config::JobConfig& job) {
  ReplayReport report;
  report.interactions = recording.interactions.size();
  report.events_recorded = recording.events.size();
  Script script{recording, report};
  ReplayRobot robot(script);
  ReplayCamera camera(script);
  ComparingSink sink(script);
  cell.robot.settle = std::chrono::milliseconds(0);
  try {
    cell::Sequencer sequencer(cell, job, robot, camera, sink);
    sequencer.run();
  } catch (const Diverged& d) {
    report.diverged = d.what();
  }
  if (!report.diverged && script.next < recording.interactions.size())
    report.diverged = fmt::format("today's code ended after interaction {} of {}", script.next,
                                  recording.interactions.size());
  return report;
}

}  // namespace parapick::record
