#include "app/daemon/run_progress.hpp"

#include <stdexcept>

#include "lib/common/log.hpp"

namespace {
const parapick::log::Part state_log("state");  // lib/common/log.hpp
}  // namespace

namespace parapick::app {

RunProgress::RunProgress(std::string path, config::RunState base,
                         std::optional<cell::EventKind> fail_at)
    : path_(std::move(path)), state_(std::move(base)), fail_at_(fail_at) {}

void RunProgress::emit(const cell::Event& e) noexcept {
  std::lock_guard write_lock(write_mutex_);
  std::unique_lock lock(mutex_);
  last_event_ = Clock::now();
  bool write = false;  // only for what no checkpoint records
  if (e.kind == cell::EventKind::operation_start) {
    state_.cycle = e.cycle;
    state_.operation = e.operation;
    state_.part = e.part;
    state_.phase = config::RunPhase::started;
  } else if (e.kind == cell::EventKind::gripping && e.phase == cell::OperationPhase::pick) {
    state_.phase =
        config::RunPhase::holding;  // the gripper is about to close: from now on a part may be held
  } else if (e.kind == cell::EventKind::pick) {
    ++picks_;
  } else if (e.kind == cell::EventKind::place) {
    state_.phase = config::RunPhase::placed;
    write =
        true;  // best effort: if it fails the file says holding, and a restart asks the operator
  } else if (e.kind == cell::EventKind::operation_end) {
    ++(e.outcome == "ok" ? succeeded_ : failed_);
    last_outcome_ = e.outcome;
  }
  if (!write) return;
  const config::RunState snap = state_;
  lock.unlock();
  try {
    config::write_state(path_, snap);
  } catch (const std::exception& ex) {
    state_log->error("{}", ex.what());
  }
}

void RunProgress::commit(const cell::Event& e) {
  std::lock_guard write_lock(write_mutex_);
  config::RunState snap;
  bool fail = false;
  {
    std::lock_guard lock(mutex_);
    snap = state_;  // emit() has already taken the event in
    if (fail_at_ && e.kind == *fail_at_) {
      fail_at_.reset();
      fail = true;
    }
  }
  if (fail)
    throw std::runtime_error(
        path_ + ": cannot write: rehearsed failure (simulation: state_write_fails_at)");
  config::write_state(path_, snap);
}

common::Json RunProgress::status() const {
  std::lock_guard lock(mutex_);
  common::Json j = common::Json::object();
  j.set("cycle", state_.cycle)
      .set("operation", state_.operation)
      .set("part", state_.part)
      .set("phase", std::string(to_string(state_.phase)));
  j.set("succeeded", succeeded_).set("failed", failed_).set("picks", picks_);
  if (!last_outcome_.empty()) j.set("last_outcome", last_outcome_);
  return j;
}

config::RunState RunProgress::snapshot() const {
  std::lock_guard lock(mutex_);
  return state_;
}

void RunProgress::set_ending(const std::string& ending) {
  std::lock_guard write_lock(write_mutex_);
  config::RunState snap;
  {
    std::lock_guard lock(mutex_);
    state_.ending = ending;
    snap = state_;
  }
  try {
    config::write_state(path_, snap);
  } catch (const std::exception& ex) {
    state_log->error("{}", ex.what());
  }
}

void RunProgress::job_changed(std::string job, std::uint64_t digest) {
  std::lock_guard lock(mutex_);
  state_.job = std::move(job);
  state_.job_digest = digest;
}

RunProgress::Clock::duration RunProgress::since_last_event() const {
  std::lock_guard lock(mutex_);
  return Clock::now() - last_event_;
}

}  // namespace parapick::app
