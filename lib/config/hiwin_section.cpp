// Reads the `hiwin:` section of the cell file (lib/config/hiwin_config.hpp).
#include <fmt/format.h>

#include "lib/config/hiwin_config.hpp"
#include "lib/config/yaml_sections.hpp"

namespace parapick::config::detail {

namespace {

std::uint16_t address(const Node& n) {
  return static_cast<std::uint16_t>(n.int_in(0, 65535));
}

/// Register ranges [first, first + count) that must not overlap, with their key names.
struct Range {
  const char* key;
  int first;
  int count;
};

void check_disjoint(const Node& regs, std::initializer_list<Range> ranges) {
  for (auto a = ranges.begin(); a != ranges.end(); ++a)
    for (auto b = a + 1; b != ranges.end(); ++b)
      if (a->first < b->first + b->count && b->first < a->first + a->count)
        regs.fail(fmt::format("{} ({}..{}) overlaps {} ({}..{}): each register has one meaning",
                              a->key, a->first, a->first + a->count - 1, b->key, b->first,
                              b->first + b->count - 1));
}

}  // namespace

void read_hiwin(const Node& h, HiwinConfig& c) {
  h.only_keys({"host", "port", "unit_id", "request_timeout_s", "connect_timeout_s",
               "reconnect_backoff_s", "registers", "commands", "motion_idle", "scale", "word_order",
               "abc_convention", "ptp", "gripper", "move"});
  if (h.has("host")) {
    const auto n = h.at("host");
    c.host = n.as_string();
    if (c.host.empty())
      n.fail("the controller's address is empty: an IPv4 address or host name, e.g. 192.168.0.1");
  }
  if (h.has("port")) c.port = static_cast<std::uint16_t>(h.at("port").int_in(1, 65535));
  if (h.has("unit_id")) c.unit_id = static_cast<std::uint8_t>(h.at("unit_id").int_in(0, 255));
  if (h.has("request_timeout_s"))
    c.request_timeout = read_seconds(h.at("request_timeout_s"), 0.01, 30);
  if (h.has("connect_timeout_s"))
    c.connect_timeout = read_seconds(h.at("connect_timeout_s"), 0.01, 60);
  if (const auto b = h.find("reconnect_backoff_s")) {
    b->only_keys({"initial", "max"});
    if (b->has("initial")) c.backoff_initial = read_seconds(b->at("initial"), 0.001, 60);
    if (b->has("max")) c.backoff_max = read_seconds(b->at("max"), 0.001, 600);
    if (c.backoff_max < c.backoff_initial)
      b->fail(fmt::format("max ({} ms) is below initial ({} ms)", c.backoff_max.count(),
                          c.backoff_initial.count()));
  }
  if (const auto r = h.find("registers")) {
    r->only_keys({"joints_ir", "pose_ir", "motion_state_ir", "trigger_hr", "command_hr",
                  "do_coil_base", "di_base"});
    auto& m = c.registers;
    if (r->has("joints_ir")) m.joints = address(r->at("joints_ir"));
    if (r->has("pose_ir")) m.pose = address(r->at("pose_ir"));
    if (r->has("motion_state_ir")) m.motion_state = address(r->at("motion_state_ir"));
    if (r->has("trigger_hr")) m.trigger = address(r->at("trigger_hr"));
    if (r->has("command_hr")) m.command = address(r->at("command_hr"));
    if (r->has("do_coil_base")) m.do_base = address(r->at("do_coil_base"));
    if (r->has("di_base")) m.di_base = address(r->at("di_base"));
  }
  if (const auto k = h.find("commands")) {
    k->only_keys({"ptp", "stop", "cartesian_target", "block_words"});
    if (k->has("ptp")) c.commands.ptp = address(k->at("ptp"));
    if (k->has("stop")) c.commands.stop = address(k->at("stop"));
    if (k->has("cartesian_target"))
      c.commands.cartesian_target = address(k->at("cartesian_target"));
    if (k->has("block_words"))
      c.commands.block_words = static_cast<std::uint16_t>(k->at("block_words").int_in(18, 123));
    if (c.commands.ptp == c.commands.stop)
      k->fail(fmt::format("ptp and stop are both command {}", c.commands.ptp));
  }
  const auto& m = c.registers;
  const Node& where = h.find("registers") ? h.at("registers") : h;
  check_disjoint(where, {{"pose_ir", m.pose, kPoseWords},
                         {"joints_ir", m.joints, kJointWords},
                         {"motion_state_ir", m.motion_state, 1}});
  check_disjoint(where, {{"trigger_hr", m.trigger, 1},
                         {"command_hr block", m.command, c.commands.block_words}});
  if (m.pose + kPoseWords > 65536 || m.joints + kJointWords > 65536 ||
      m.command + c.commands.block_words > 65536)
    where.fail("a register block runs past address 65535");

  if (h.has("motion_idle")) c.motion_idle = h.at("motion_idle").int_in(0, 65535);
  if (const auto s = h.find("scale")) {
    s->only_keys({"mm", "deg"});
    if (s->has("mm")) c.scale_mm = s->at("mm").number_in(1, 1e6, "counts per mm");
    if (s->has("deg")) c.scale_deg = s->at("deg").number_in(1, 1e6, "counts per degree");
  }
  if (h.has("word_order")) {
    const auto n = h.at("word_order");
    const std::string w = n.as_string();
    if (w == "low_first")
      c.word_order = WordOrder::low_first;
    else if (w == "high_first")
      c.word_order = WordOrder::high_first;
    else
      n.fail(fmt::format("'{}' is not allowed: low_first (HIWIN community code) or high_first", w));
  }
  if (h.has("abc_convention")) {
    const auto n = h.at("abc_convention");
    c.abc_convention = n.as_string();
    if (c.abc_convention != "rz_ry_rx")
      n.fail(
          fmt::format("'{}' is not allowed: rz_ry_rx (R = Rz(C) Ry(B) Rx(A)) is the only "
                      "convention implemented",
                      c.abc_convention));
  }
  if (const auto p = h.find("ptp")) {
    p->only_keys({"velocity", "acceleration", "tool", "base"});
    if (p->has("velocity"))
      c.ptp_velocity = static_cast<std::uint16_t>(p->at("velocity").int_in(1, 100));
    if (p->has("acceleration"))
      c.ptp_acceleration = static_cast<std::uint16_t>(p->at("acceleration").int_in(1, 100));
    if (p->has("tool")) c.tool_number = static_cast<std::uint16_t>(p->at("tool").int_in(0, 15));
    if (p->has("base")) c.base_number = static_cast<std::uint16_t>(p->at("base").int_in(0, 31));
  }
  if (const auto g = h.find("gripper")) {
    g->only_keys({"do", "closed_when_on", "time_s", "part_present_di"});
    if (g->has("do")) c.gripper_do = g->at("do").int_in(1, 4096);
    if (g->has("closed_when_on")) c.gripper_closed_when_on = g->at("closed_when_on").as_bool();
    if (g->has("time_s")) c.gripper_time = read_seconds(g->at("time_s"), 0, 10);
    if (g->has("part_present_di")) c.part_present_di = g->at("part_present_di").int_in(1, 4096);
  }
  if (const auto mv = h.find("move")) {
    mv->only_keys({"start_timeout_s", "poll_interval_s", "expected_speed_mm_s",
                   "expected_speed_deg_s", "finish_margin_s", "arrive_tolerance_mm",
                   "arrive_tolerance_deg"});
    if (mv->has("start_timeout_s"))
      c.start_timeout = read_seconds(mv->at("start_timeout_s"), 0.01, 10);
    if (mv->has("poll_interval_s"))
      c.poll_interval = read_seconds(mv->at("poll_interval_s"), 0.001, 1);
    if (mv->has("expected_speed_mm_s"))
      c.expected_speed_mm_s = mv->at("expected_speed_mm_s").number_in(1, 5000, "mm/s");
    if (mv->has("expected_speed_deg_s"))
      c.expected_speed_deg_s = mv->at("expected_speed_deg_s").number_in(1, 1000, "degrees/s");
    if (mv->has("finish_margin_s"))
      c.finish_margin = read_seconds(mv->at("finish_margin_s"), 0, 60);
    if (mv->has("arrive_tolerance_mm"))
      c.arrive_tolerance_mm = mv->at("arrive_tolerance_mm").number_in(0.001, 10, "mm");
    if (mv->has("arrive_tolerance_deg"))
      c.arrive_tolerance_deg = mv->at("arrive_tolerance_deg").number_in(0.001, 10, "degrees");
  }
}

}  // namespace parapick::config::detail
