#include "drivers/record/recorder.hpp"

#include <fmt/format.h>

#include <filesystem>

#include "drivers/camera/image_file.hpp"
#include "lib/common/file_io.hpp"
#include "lib/common/log.hpp"

namespace {
const parapick::log::Part recording_log("recording");  // lib/common/log.hpp
}  // namespace

namespace parapick::record {

namespace fs = std::filesystem;

Recorder::Recorder(const std::string& dir, const std::string& cell_text,
                   const std::string& job_text)
    : dir_(dir) {
  std::error_code ec;
  if (fs::exists(fs::path(dir) / "interactions.jsonl"))
    throw std::runtime_error(
        fmt::format("{}: already holds a recording; give a new directory", dir));
  fs::create_directories(fs::path(dir) / "frames", ec);
  if (ec)
    throw std::runtime_error(
        fmt::format("{}: cannot create the recording directory: {}", dir, ec.message()));
  common::write_file_atomically((fs::path(dir) / "cell.yaml").string(), cell_text);
  common::write_file_atomically((fs::path(dir) / "job.yaml").string(), job_text);
  interactions_.open(fs::path(dir) / "interactions.jsonl");
  events_.open(fs::path(dir) / "events.jsonl");
  if (!interactions_ || !events_)
    throw std::runtime_error(fmt::format("{}: cannot write the recording", dir));
}

void Recorder::log(const config::Interaction& i) {
  std::lock_guard lock(mutex_);
  interactions_ << config::to_line(i) << "\n";
  interactions_.flush();
}

std::string Recorder::store_frame(const cv::Mat& bgr) {
  std::lock_guard lock(mutex_);
  std::string name = fmt::format("frames/{:06d}.png", ++frames_);
  drivers::write_image((fs::path(dir_) / name).string(), bgr);
  return name;
}

void Recorder::log_event(const cell::Event& e) {
  std::lock_guard lock(mutex_);
  events_ << cell::canonical_event_line(e) << "\n";
  events_.flush();
}

namespace {
template <typename F>
void logged(Recorder& rec, config::Interaction i, F&& call) {
  try {
    call();
  } catch (const ports::RobotError& e) {
    i.error_kind = static_cast<int>(e.kind());
    i.error_message = e.what();
    rec.log(i);
    throw;
  }
  rec.log(i);
}
}  // namespace

geometry::Pose RecordingRobot::base_T_tool() {
  config::Interaction i;
  i.call = config::Interaction::Call::pose;
  i.pose = inner().base_T_tool();
  rec_.log(i);
  return i.pose;
}

void RecordingRobot::move_ptp(const geometry::Pose& base_T_tool,
                              std::chrono::milliseconds deadline) {
  config::Interaction i;
  i.call = config::Interaction::Call::move;
  i.pose = base_T_tool;
  logged(rec_, i, [&] { inner().move_ptp(base_T_tool, deadline); });
}

void RecordingRobot::set_gripper(bool closed, std::chrono::milliseconds deadline) {
  config::Interaction i;
  i.call = config::Interaction::Call::gripper;
  i.closed = closed;
  logged(rec_, i, [&] { inner().set_gripper(closed, deadline); });
}

ports::Frame RecordingCamera::frame_after(std::chrono::steady_clock::time_point after,
                                          std::chrono::milliseconds deadline) {
  config::Interaction i;
  i.call = config::Interaction::Call::frame;
  try {
    ports::Frame f = inner_.frame_after(after, deadline);
    i.file = rec_.store_frame(f.bgr);
    rec_.log(i);
    return f;
  } catch (const ports::CameraError& e) {
    i.error_kind = 0;
    i.error_message = e.what();
    rec_.log(i);
    throw;
  }
}

void RecordingSink::emit(const cell::Event& e) noexcept {
  try {
    rec_.log_event(e);
  } catch (const std::exception& ex) {
    recording_log->error("{}", ex.what());
  }
}

}  // namespace parapick::record
