// parapick-fake-hiwin: a fake HIWIN HRSS controller on 127.0.0.1, for trying parapick without an
// arm and for tests outside the C++ suite. Serves the default register map (shared/HIWIN.md) or
// the `hiwin:` section of a cell file, simulates motion time and the pose, and injects faults.
#include <fmt/format.h>
#include <signal.h>

#include <CLI/CLI.hpp>
#include <iostream>

#include "drivers/fake/hiwin_controller.hpp"
#include "lib/config/cell_file.hpp"

namespace {

bool parse_exception(const std::string& text, parapick::drivers::FakeHiwinFaults::Exception& ex) {
  unsigned fc = 0, address = 0, code = 0;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%x:%u:%u%c", &fc, &address, &code, &tail) != 3 || fc > 0xFF ||
      address > 65535 || code > 255)
    return false;
  ex.function = static_cast<std::uint8_t>(fc);
  ex.address = static_cast<std::uint16_t>(address);
  ex.code = static_cast<std::uint8_t>(code);
  return true;
}

}  // namespace

namespace {
int run(int argc, char** argv) {
  using namespace parapick;
  CLI::App app{
      "parapick-fake-hiwin - a fake HIWIN HRSS controller serving the Modbus TCP register map on "
      "127.0.0.1.\n"
      "PTP and STOP through the mailbox, motion time, pose and motion state, the gripper coil; "
      "faults on request.\n"
      "Example: parapick-fake-hiwin --port 15020 &  parapick run config/jobs/demo.yaml --cell "
      "config/cell.fake-hiwin.yaml --dry-run"};
  std::uint16_t port = 15020;
  std::string cell_path;
  drivers::FakeHiwinOptions options;
  drivers::FakeHiwinFaults faults;
  std::vector<double> start;
  bool busy = false;
  int delay_ms = 0, drop_ms = -1, refuse_ms = 0;
  std::string exception;
  app.add_option("--port", port, "TCP port on 127.0.0.1 (0: any free port, printed)")
      ->capture_default_str();
  app.add_option(
      "--cell", cell_path,
      "Serve the register map of this cell file's hiwin: section instead of the default");
  app.add_option("--time-scale", options.time_scale, "Motion time factor: 0 instant, 1 real time")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 100.0));
  app.add_option("--speed-mm-s", options.speed_mm_s, "Linear speed at velocity 100 %")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 10000.0));
  app.add_option("--speed-deg-s", options.speed_deg_s, "Angular speed at velocity 100 %")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 3000.0));
  app.add_option("--start", start,
                 "Start pose X,Y,Z,A,B,C (mm, degrees); default 450,0,400,180,0,0")
      ->delimiter(',')
      ->expected(6);
  app.add_flag("--busy", busy, "Report motion state 2 (running) until a STOP");
  app.add_option("--command-log", options.command_log,
                 "Append every command that reaches the arm (PTP and STOP triggers, coil writes) "
                 "to this file as JSON lines");
  auto* f = app.add_option_group("Faults");
  f->add_option("--delay-ms", delay_ms, "Answer every request this late")
      ->check(CLI::Range(0, 600000));
  f->add_flag("--fragment", faults.fragment, "Send every answer one byte at a time");
  f->add_option("--exception", exception,
                "Answer FC:ADDRESS with exception CODE, e.g. 04:400:2 (FC in hex; 0: any)");
  f->add_option("--drop-after-motion-ms", drop_ms,
                "Close every connection this long after the first motion starts (motion goes on)");
  f->add_option("--refuse-ms", refuse_ms, "After a drop, refuse new connections this long")
      ->check(CLI::Range(0, 600000));
  f->add_flag("--never-finish", faults.never_finish, "A started motion never ends");
  f->add_flag("--ignore-trigger", faults.ignore_trigger, "Never execute the mailbox");
  f->add_flag("--silent", faults.silent, "Read requests, never answer");
  f->add_flag("--wrong-transaction", faults.wrong_transaction,
              "Answer with the wrong transaction id");
  f->add_flag("--wrong-unit", faults.wrong_unit, "Answer with the wrong unit id");
  CLI11_PARSE(app, argc, argv);

  try {
    config::HiwinConfig map;
    if (!cell_path.empty()) map = config::load_cell_file(cell_path).hiwin;
    options.port = port;
    if (!start.empty())
      options.start = {start[0], start[1], start[2], start[3], start[4], start[5]};
    if (busy) options.motion_state_at_start = 2;
    faults.response_delay = std::chrono::milliseconds(delay_ms);
    if (drop_ms >= 0) faults.drop_after_motion_start = std::chrono::milliseconds(drop_ms);
    faults.refuse_connections_for = std::chrono::milliseconds(refuse_ms);
    if (!exception.empty()) {
      drivers::FakeHiwinFaults::Exception ex;
      if (!parse_exception(exception, ex)) {
        std::cerr << fmt::format(
            "parapick-fake-hiwin: --exception '{}': expected FC:ADDRESS:CODE, e.g. 04:400:2\n",
            exception);
        return 2;
      }
      faults.exception = ex;
    }

    // Signals are taken by sigwait on this thread; the server thread never sees them.
    sigset_t signals;
    sigemptyset(&signals);
    sigaddset(&signals, SIGINT);
    sigaddset(&signals, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &signals, nullptr);

    drivers::FakeHiwinController controller(map, options);
    controller.set_faults(faults);
    controller.start();
    std::cout << fmt::format("parapick-fake-hiwin: serving on 127.0.0.1:{}", controller.port())
              << std::endl;
    int received = 0;
    sigwait(&signals, &received);
    controller.shutdown();
    std::cout << fmt::format("parapick-fake-hiwin: {} motions, {} stops, {} connections; bye",
                             controller.motions_started(), controller.stops_executed(),
                             controller.connections_accepted())
              << std::endl;
  } catch (const std::exception& e) {
    std::cerr << "parapick-fake-hiwin: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
}  // namespace

// What escapes run() (an allocation failing while the command line is built, say) is reported and
// is exit status 2, never std::terminate.
int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "parapick-fake-hiwin: error: " << e.what() << "\n";
  } catch (...) {
    std::cerr << "parapick-fake-hiwin: error: an unknown exception\n";
  }
  return 2;
}
