#include "drivers/record/snapshot.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "drivers/camera/image_file.hpp"
#include "lib/common/file_io.hpp"
#include "lib/common/log.hpp"
#include "lib/common/time.hpp"

namespace {
const parapick::log::Part snapshot_log("snapshot");  // lib/common/log.hpp
}  // namespace

namespace parapick::record {

namespace fs = std::filesystem;

ports::Frame SnapshotCamera::frame_after(std::chrono::steady_clock::time_point after,
                                         std::chrono::milliseconds deadline) {
  ports::Frame f = inner_.frame_after(after, deadline);
  last_->set(f.bgr);
  return f;
}

SnapshotSink::SnapshotSink(std::string dir, config::SnapshotPolicy policy,
                           std::shared_ptr<const LastFrame> frames)
    : dir_(std::move(dir)), policy_(policy), frames_(std::move(frames)) {}

int SnapshotSink::written() const {
  std::lock_guard lock(mutex_);
  return written_;
}

void SnapshotSink::emit(const cell::Event& e) noexcept {
  try {
    std::lock_guard lock(mutex_);
    recent_.push_back(e);
    while (recent_.size() > static_cast<std::size_t>(policy_.last_events)) recent_.pop_front();
    if (e.kind == cell::EventKind::operation_start) last_corners_.reset();
    if (e.corners_px) last_corners_ = e.corners_px;
    if (e.kind == cell::EventKind::operation_end && e.outcome != "ok" && policy_.max_files > 0)
      write(e);
  } catch (const std::exception& ex) {
    snapshot_log->error("{}", ex.what());  // a failing disk loses the snapshot, not the run
  } catch (...) {
  }
}

void SnapshotSink::write(const cell::Event& end) {
  const bool timed = end.time.time_since_epoch().count() != 0;
  std::string stamp = common::iso_utc_ms(timed ? end.time : std::chrono::system_clock::now());
  std::erase(stamp, '-');
  std::erase(stamp, ':');
  const std::string base = fmt::format("snap-{}-c{}-o{}-{}", stamp, end.cycle, end.operation,
                                       end.outcome.empty() ? "failed" : end.outcome);
  std::error_code ec;
  fs::create_directories(dir_, ec);
  const cv::Mat frame = frames_->get();
  if (!frame.empty()) {
    cv::Mat shown = frame.clone();
    const cv::Scalar colour = last_corners_ ? cv::Scalar(0, 220, 255) : cv::Scalar(0, 0, 255);
    if (last_corners_) {
      std::vector<cv::Point> poly;
      for (const auto& c : *last_corners_)
        poly.emplace_back(static_cast<int>(std::lround(c.x())),
                          static_cast<int>(std::lround(c.y())));
      cv::polylines(shown, poly, true, colour, 3, cv::LINE_AA);
      for (std::size_t k = 0; k < poly.size(); ++k)
        cv::putText(shown, std::to_string(k + 1), poly[k] + cv::Point(6, -6),
                    cv::FONT_HERSHEY_SIMPLEX, 1.0, colour, 2, cv::LINE_AA);
    }
    const std::string caption = fmt::format("{} -> {}, cycle {} op {}: {}", end.part, end.target,
                                            end.cycle, end.operation, end.outcome);
    const double scale =
        0.9 * shown.cols /
        std::max(1, cv::getTextSize(caption, cv::FONT_HERSHEY_SIMPLEX, 1.0, 2, nullptr).width);
    const double size = std::clamp(scale, 0.5, 1.2);
    cv::putText(shown, caption, {12, 40}, cv::FONT_HERSHEY_SIMPLEX, size, cv::Scalar(0, 0, 0), 5,
                cv::LINE_AA);
    cv::putText(shown, caption, {12, 40}, cv::FONT_HERSHEY_SIMPLEX, size, cv::Scalar(255, 255, 255),
                2, cv::LINE_AA);
    cv::Mat half;
    cv::resize(shown, half, cv::Size(), 0.5, 0.5, cv::INTER_AREA);
    std::vector<uchar> jpeg;
    cv::imencode(".jpg", half, jpeg, {cv::IMWRITE_JPEG_QUALITY, 85});
    common::write_file_atomically((fs::path(dir_) / (base + ".jpg")).string(),
                                  std::string(jpeg.begin(), jpeg.end()));
  }
  std::string lines;
  for (const auto& e : recent_) lines += cell::to_json(e).dump() + "\n";
  common::write_file_atomically((fs::path(dir_) / (base + ".jsonl")).string(), lines);
  ++written_;
  // Pairs of files: twice the count.
  cell::enforce_cap(dir_, "snap-", policy_.max_total_bytes, 2 * policy_.max_files, base + ".jsonl");
}

}  // namespace parapick::record
