// Shows a job's progress to a person: on a terminal one line rewritten in place; in a pipe or a
// log, one line per operation milestone (spdlog, logger "run").
#pragma once

#include <cstddef>
#include <memory>

#include "lib/cell/events.hpp"

namespace spdlog {
class logger;
}

namespace parapick::app {

class ConsoleProgress final : public cell::EventSink {
 public:
  ConsoleProgress(std::size_t operations_per_cycle, int cycles, bool terminal);
  void emit(const cell::Event& e) noexcept override;

 private:
  std::size_t per_cycle_;
  int cycles_;
  bool terminal_;
  std::shared_ptr<spdlog::logger> log_;
};

}  // namespace parapick::app
