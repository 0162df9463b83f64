// Recording a run (lib/config/recording_file.hpp): decorators around the robot and the camera that
// log every call in order and keep every frame, and an event sink for the decisions. Everything is
// flushed line by line, so a run that dies leaves a usable recording up to that point.
// Thread-safety: the Recorder locks; the decorators are as their ports.
#pragma once

#include <fstream>
#include <mutex>
#include <string>

#include "lib/cell/events.hpp"
#include "lib/config/recording_file.hpp"
#include "lib/ports/camera.hpp"
#include "lib/ports/forwarding_robot.hpp"

namespace parapick::record {

class Recorder {
 public:
  /// Creates DIR (and DIR/frames), writes the cell and job texts. Throws std::runtime_error naming
  /// the path when DIR cannot be written or already holds a recording.
  Recorder(const std::string& dir, const std::string& cell_text, const std::string& job_text);

  void log(const config::Interaction& i);
  /// Stores a frame; returns its file name relative to the recording.
  std::string store_frame(const cv::Mat& bgr);
  void log_event(const cell::Event& e);
  int frames() const { return frames_; }
  const std::string& dir() const { return dir_; }

 private:
  std::string dir_;
  std::ofstream interactions_, events_;
  std::mutex mutex_;
  int frames_ = 0;
};

class RecordingRobot final : public ports::ForwardingRobot {
 public:
  RecordingRobot(ports::Robot& inner, Recorder& rec) : ForwardingRobot(inner), rec_(rec) {}
  geometry::Pose base_T_tool() override;
  void move_ptp(const geometry::Pose& base_T_tool, std::chrono::milliseconds deadline) override;
  void set_gripper(bool closed, std::chrono::milliseconds deadline) override;

 private:
  Recorder& rec_;
};

class RecordingCamera final : public ports::Camera {
 public:
  RecordingCamera(ports::Camera& inner, Recorder& rec) : inner_(inner), rec_(rec) {}
  ports::Frame frame_after(std::chrono::steady_clock::time_point after,
                           std::chrono::milliseconds deadline) override;

 private:
  ports::Camera& inner_;
  Recorder& rec_;
};

class RecordingSink final : public cell::EventSink {
 public:
  explicit RecordingSink(Recorder& rec) : rec_(rec) {}
  void emit(const cell::Event& e) noexcept override;

 private:
  Recorder& rec_;
};

}  // namespace parapick::record
