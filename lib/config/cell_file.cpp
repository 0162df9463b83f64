#include "lib/config/cell_file.hpp"

#include <cstdio>

#include <fmt/format.h>

#include "lib/common/address.hpp"
#include "lib/config/yaml_sections.hpp"

namespace parapick::config {

namespace {

using detail::Node;

void read_detector(const Node& d, vision::DetectorOptions& o) {
  d.only_keys({"method", "decimation", "min_area_px2", "max_shape_residual", "max_line_rms_px",
               "max_reprojection_px", "min_solidity", "min_contrast", "border_margin_px",
               "ambiguity_margin_px", "edge_half_window_px", "edge_channel"});
  if (const auto m = d.find("method")) {
    const std::string v = m->as_string();
    if (v == "subpixel")
      o.method = vision::DetectionMethod::subpixel;
    else if (v == "paper")
      o.method = vision::DetectionMethod::paper;
    else
      m->fail(fmt::format(
          "'{}' is not allowed: subpixel (ours) or paper (the paper's contour vertices)", v));
  }
  if (const auto c = d.find("edge_channel")) {
    const std::string v = c->as_string();
    if (v == "luma")
      o.edge_channel = vision::EdgeChannel::luma;
    else if (v == "colour")
      o.edge_channel = vision::EdgeChannel::colour;
    else
      c->fail(
          fmt::format("'{}' is not allowed: luma (MJPG and YUYV webcams: their chroma is at half "
                      "resolution) or colour "
                      "(frames with full-resolution chroma)",
                      v));
  }
  if (d.has("decimation")) o.decimation = d.at("decimation").int_in(1, 8);
  if (d.has("min_area_px2")) o.min_area_px2 = d.at("min_area_px2").number_in(16, 1e8, "px^2");
  if (d.has("max_shape_residual"))
    o.max_shape_residual = d.at("max_shape_residual").number_in(0.001, 1.0);
  if (d.has("max_line_rms_px"))
    o.max_line_rms_px = d.at("max_line_rms_px").number_in(0.01, 10, "px");
  if (d.has("max_reprojection_px"))
    o.max_reprojection_px = d.at("max_reprojection_px").number_in(0.01, 10, "px");
  if (d.has("min_solidity")) o.min_solidity = d.at("min_solidity").number_in(0.5, 1.0);
  if (d.has("min_contrast")) o.min_contrast = d.at("min_contrast").number_in(1, 255, "grey levels");
  if (d.has("border_margin_px"))
    o.border_margin_px = d.at("border_margin_px").number_in(0, 100, "px");
  if (d.has("ambiguity_margin_px"))
    o.ambiguity_margin_px = d.at("ambiguity_margin_px").number_in(0, 1000, "px");
  if (d.has("edge_half_window_px")) {
    const auto n = d.at("edge_half_window_px");
    o.edge_half_window_px = n.as_int();
    if (o.edge_half_window_px != 0 && (o.edge_half_window_px < 2 || o.edge_half_window_px > 30))
      n.fail(n.text() + " is not allowed: 0 (measure the blur) or a whole number 2 to 30");
  }
}

void read_capture(const Node& c, CaptureConfig& cap, const vision::CameraModel& camera) {
  c.only_keys({"source", "size_px", "rotate_deg", "fps", "pixel_format", "exposure", "gain",
               "white_balance_k", "focus", "latency_s", "reconnect_backoff_s"});
  if (c.has("source")) {
    const auto n = c.at("source");
    cap.source = n.as_string();
    if (cap.source.empty() || cap.source == "images:" || cap.source == "video:")
      n.fail(
          "empty: a V4L2 device such as /dev/video0 or /dev/v4l/by-id/..., images:DIR or "
          "video:FILE");
  }
  if (c.has("size_px")) {
    const auto v = c.at("size_px").numbers(2);
    cap.width_px = static_cast<int>(v[0]);
    cap.height_px = static_cast<int>(v[1]);
    if (v[0] < 16 || v[1] < 16 || v[0] > 10000 || v[1] > 10000 || v[0] != cap.width_px ||
        v[1] != cap.height_px)
      c.at("size_px").fail(c.at("size_px").text() +
                           " is not allowed: whole numbers of pixels, 16 to 10000");
  }
  if (c.has("rotate_deg")) {
    const auto n = c.at("rotate_deg");
    cap.rotate_deg = n.as_int();
    if (cap.rotate_deg != 0 && cap.rotate_deg != 90 && cap.rotate_deg != 180 &&
        cap.rotate_deg != 270)
      n.fail(n.text() + " is not allowed: 0, 90, 180 or 270 (clockwise)");
  }
  if (c.has("fps")) cap.fps = c.at("fps").number_in(1, 240, "frames per second");
  if (c.has("pixel_format")) {
    const auto n = c.at("pixel_format");
    cap.pixel_format = n.as_string();
    if (cap.pixel_format != "MJPG" && cap.pixel_format != "YUYV")
      n.fail(fmt::format("'{}' is not allowed: MJPG or YUYV", cap.pixel_format));
  }
  if (c.has("exposure"))
    cap.exposure = c.at("exposure").number_in(1, 100000, "(V4L2 exposure_time_absolute, 100 us)");
  if (c.has("gain")) cap.gain = c.at("gain").number_in(0, 10000);
  if (c.has("white_balance_k"))
    cap.white_balance_k = c.at("white_balance_k").number_in(1000, 15000, "K");
  if (c.has("focus")) cap.focus = c.at("focus").number_in(0, 10000, "(V4L2 focus_absolute)");
  if (c.has("latency_s")) cap.latency = detail::read_seconds(c.at("latency_s"), 0, 2);
  if (const auto b = c.find("reconnect_backoff_s")) {
    b->only_keys({"initial", "max"});
    if (b->has("initial")) cap.backoff_initial = detail::read_seconds(b->at("initial"), 0.01, 60);
    if (b->has("max")) cap.backoff_max = detail::read_seconds(b->at("max"), 0.01, 600);
  }
  const bool turned = cap.rotate_deg % 180 != 0;
  const int w = turned ? cap.height_px : cap.width_px, h = turned ? cap.width_px : cap.height_px;
  if (w != camera.width_px || h != camera.height_px)
    c.fail(fmt::format(
        "size_px [{}, {}] turned by {} degrees gives {}x{} px, but camera.image_size_px is [{}, "
        "{}]",
        cap.width_px, cap.height_px, cap.rotate_deg, w, h, camera.width_px, camera.height_px));
}

void read_robot(const Node& r, RobotConfig& robot) {
  r.only_keys({"driver", "move_timeout_s", "gripper_timeout_s", "settle_s", "home"});
  if (r.has("driver")) {
    const auto n = r.at("driver");
    robot.driver = n.as_string();
    if (robot.driver != "fake" && robot.driver != "hiwin")
      n.fail(fmt::format("'{}' is not allowed: fake (the simulated cell) or hiwin", robot.driver));
  }
  if (r.has("move_timeout_s"))
    robot.move_timeout = detail::read_seconds(r.at("move_timeout_s"), 0.1, 600);
  if (r.has("gripper_timeout_s"))
    robot.gripper_timeout = detail::read_seconds(r.at("gripper_timeout_s"), 0.05, 60);
  if (r.has("settle_s")) robot.settle = detail::read_seconds(r.at("settle_s"), 0, 10);
  if (r.has("home")) robot.base_T_tool_home = detail::read_pose(r.at("home"));
}

void read_strategy(const Node& s, CellConfig& cfg) {
  s.only_keys({"name", "epsilon_px", "delta_px", "max_moves", "gains", "lateral_tol_mm",
               "depth_tol_mm", "angle_tol_deg", "frames_per_look", "frames_near_tolerance",
               "detection_attempts", "learn"});
  auto& a = cfg.alignment;
  if (s.has("name")) {
    const auto n = s.at("name");
    const std::string name = n.as_string();
    if (name == "paper")
      a.strategy = control::Strategy::paper;
    else if (name == "fast")
      a.strategy = control::Strategy::fast;
    else
      n.fail(fmt::format("'{}' is not allowed: paper (as published) or fast (ours)", name));
  }
  if (s.has("epsilon_px")) a.epsilon_px = s.at("epsilon_px").number_in(0.01, 100, "px");
  if (s.has("delta_px")) a.delta_px = s.at("delta_px").number_in(0.01, 100, "px");
  if (s.has("max_moves")) a.max_moves = s.at("max_moves").int_in(1, 200);
  if (s.has("lateral_tol_mm")) a.lateral_tol_mm = s.at("lateral_tol_mm").number_in(0.001, 50, "mm");
  if (s.has("depth_tol_mm")) a.depth_tol_mm = s.at("depth_tol_mm").number_in(0.001, 50, "mm");
  if (s.has("angle_tol_deg"))
    a.angle_tol_deg = s.at("angle_tol_deg").number_in(0.001, 20, "degrees");
  if (s.has("frames_per_look")) cfg.frames_per_look = s.at("frames_per_look").int_in(1, 30);
  if (s.has("frames_near_tolerance"))
    a.frames_near_tolerance = s.at("frames_near_tolerance").int_in(0, 60);
  if (s.has("detection_attempts"))
    cfg.detection_attempts = s.at("detection_attempts").int_in(1, 100);
  if (const auto l = s.find("learn")) {
    if (const auto r = l->find("rate")) {
      r->number_in(0.01, 1.0);  // as it was allowed, so that a typo is still an error
      cfg.notices.push_back(
          r->error("ignored: 'rate' is no longer a setting, the correction is fitted over each "
                   "station's last 'window' alignments (default 8, 2..50); remove it")
              .what());
    }
    l->only_keys({"enabled", "rate", "window", "max_residual_mm", "max_residual_deg"});
    auto& c = cfg.learn;
    if (l->has("enabled")) c.enabled = l->at("enabled").as_bool();
    if (l->has("window")) c.window = l->at("window").int_in(2, 50);
    if (l->has("max_residual_mm"))
      c.max_residual_mm = l->at("max_residual_mm").number_in(0.01, 50, "mm");
    if (l->has("max_residual_deg"))
      c.max_residual_deg = l->at("max_residual_deg").number_in(0.01, 20, "degrees");
  }
  if (const auto g = s.find("gains")) {
    g->only_keys({"units", "k1_mm_per_px", "k2_mm_per_px", "k_deg_per_px", "k5", "k6"});
    auto& k = a.gains;
    if (const auto u = g->find("units")) {
      const std::string v = u->as_string();
      if (v == "mm_per_px")
        k.units = control::GainUnits::mm_per_px;
      else if (v == "depth_normalised")
        k.units = control::GainUnits::depth_normalised;
      else
        u->fail(fmt::format(
            "'{}' is not allowed: mm_per_px (K1, K2 in mm per px of error) or depth_normalised "
            "(K1, K2 fractions of the error, turned into mm at the eq. 3 depth)",
            v));
    }
    if (g->has("k1_mm_per_px"))
      k.k1_mm_per_px = g->at("k1_mm_per_px").number_in(0.001, 10, "mm/px");
    if (g->has("k2_mm_per_px"))
      k.k2_mm_per_px = g->at("k2_mm_per_px").number_in(0.001, 10, "mm/px");
    if (g->has("k_deg_per_px"))
      k.k_deg_per_px = g->at("k_deg_per_px").number_in(0.001, 10, "degrees/px");
    if (g->has("k5")) k.k5 = g->at("k5").number_in(0.01, 2);
    if (g->has("k6")) k.k6 = g->at("k6").number_in(0.01, 2);
  }
}

int time_of_day_min(const Node& n) {
  const std::string t = n.as_string();
  int h = -1, m = -1;
  char rest = 0;
  if (std::sscanf(t.c_str(), "%d:%d%c", &h, &m, &rest) != 2 || h < 0 || h > 23 || m < 0 || m > 59 ||
      t.size() != 5)
    n.fail("a time of day HH:MM is allowed, e.g. \"06:00\"");
  return h * 60 + m;
}

void read_logging(const Node& l, LogPolicy& p) {
  l.only_keys({"dir", "per", "shift_starts", "max_total_mb", "snapshots"});
  if (l.has("dir")) p.dir = l.at("dir").as_string();
  if (const auto per = l.find("per")) {
    const std::string v = per->as_string();
    if (v != "day" && v != "shift") per->fail("day or shift is allowed");
    p.per_shift = v == "shift";
  }
  if (const auto s = l.find("shift_starts")) {
    s->require_sequence();
    if (s->size() == 0) s->fail("at least one shift start is needed");
    p.shift_starts_min.clear();
    for (std::size_t i = 0; i < s->size(); ++i) {
      const int m = time_of_day_min(s->at(i));
      if (!p.shift_starts_min.empty() && m <= p.shift_starts_min.back())
        s->at(i).fail("shift starts must be in ascending order");
      p.shift_starts_min.push_back(m);
    }
  }
  if (l.has("max_total_mb"))
    p.max_total_bytes =
        static_cast<std::uint64_t>(l.at("max_total_mb").number_in(1, 1e6) * (1 << 20));
  if (const auto s = l.find("snapshots")) {
    s->only_keys({"max_files", "max_total_mb", "last_events"});
    if (s->has("max_files")) p.snapshots.max_files = s->at("max_files").int_in(0, 100000);
    if (s->has("max_total_mb"))
      p.snapshots.max_total_bytes =
          static_cast<std::uint64_t>(s->at("max_total_mb").number_in(1, 1e6) * (1 << 20));
    if (s->has("last_events")) p.snapshots.last_events = s->at("last_events").int_in(1, 10000);
  }
}

void read_limits(const Node& l, Limits& lim) {
  l.only_keys({"workspace_mm", "coarse_step", "fine_step", "transfer_step", "frame_timeout_s"});
  if (const auto w = l.find("workspace_mm")) {
    w->only_keys({"min", "max"});
    lim.workspace_min_mm = detail::read_vec3(w->at("min"));
    lim.workspace_max_mm = detail::read_vec3(w->at("max"));
    for (int i = 0; i < 3; ++i)
      if (!(lim.workspace_min_mm[i] < lim.workspace_max_mm[i]))
        w->fail("min must be below max on every axis: got min " + w->at("min").text() + ", max " +
                w->at("max").text());
  }
  auto step = [](const Node& n, double& mm, double& deg) {
    n.only_keys({"mm", "deg"});
    if (n.has("mm")) mm = n.at("mm").number_in(0.01, 2000, "mm");
    if (n.has("deg")) deg = n.at("deg").number_in(0.01, 180, "degrees");
  };
  if (const auto c = l.find("coarse_step"))
    step(*c, lim.max_coarse_step_mm, lim.max_coarse_step_deg);
  if (const auto f = l.find("fine_step")) step(*f, lim.max_fine_step_mm, lim.max_fine_step_deg);
  if (const auto t = l.find("transfer_step"))
    step(*t, lim.max_transfer_step_mm, lim.max_transfer_step_deg);
  if (l.has("frame_timeout_s"))
    lim.frame_timeout = detail::read_seconds(l.at("frame_timeout_s"), 0.01, 60);
}

void read_recovery(const Node& r, RecoveryPolicy& policy) {
  r.only_keys({"marker_not_found", "ambiguous", "marker_left_image", "not_converged",
               "step_too_large", "outside_workspace", "robot_fault", "camera_fault", "link_lost",
               "part_not_gripped", "placed_off", "part_lost"});
  for (std::size_t i = 1; i < kConfigurableOutcomes; ++i) {
    const auto o = static_cast<Outcome>(i);
    const std::string key(to_string(o));
    const auto n = r.find(key);
    if (!n) continue;
    n->only_keys({"action", "attempts"});
    const auto a = n->at("action");
    const std::string act = a.as_string();
    Recovery rec;
    if (act == "retry")
      rec.action = RecoveryAction::retry;
    else if (act == "skip")
      rec.action = RecoveryAction::skip;
    else if (act == "stop")
      rec.action = RecoveryAction::stop;
    else
      a.fail(
          fmt::format("'{}' is not allowed: retry, skip (the operation) or stop (the job)", act));
    // Not seen where it was released: it may have fallen, or stuck to a finger and be in the
    // gripper still; the next pick must not start before someone has looked.
    if (o == Outcome::part_lost && rec.action != RecoveryAction::stop)
      a.fail(
          fmt::format("'{}' is not allowed for part_lost: stop (the part may still be in the "
                      "gripper, or anywhere in the cell)",
                      act));
    if (n->has("attempts"))
      rec.attempts = n->at("attempts").int_in(0, 100);
    else if (rec.action == RecoveryAction::retry)
      rec.attempts = 1;
    policy[o] = rec;
  }
}

void read_sim(const Node& s, SimConfig& sim, const vision::CameraModel& configured) {
  s.only_keys({"camera", "hand_eye_error", "kinematic_error", "motion", "time_scale", "effects",
               "table", "scatter", "seed", "reference_marker_at"});
  if (s.has("reference_marker_at"))
    sim.reference_marker_at = detail::read_pose(s.at("reference_marker_at"));
  if (s.has("camera")) sim.true_camera = detail::read_camera(s.at("camera"), configured.response);
  if (s.has("hand_eye_error")) sim.hand_eye_error = detail::read_pose(s.at("hand_eye_error"));
  if (const auto k = s.find("kinematic_error")) {
    k->only_keys({"scale", "rotation_deg_per_m", "repeat_mm", "repeat_deg"});
    if (k->has("scale")) sim.kinematics.scale = k->at("scale").number_in(-0.1, 0.1, "(relative)");
    if (k->has("rotation_deg_per_m"))
      sim.kinematics.rotation_rad_per_mm =
          geometry::deg_to_rad(k->at("rotation_deg_per_m").number_in(0, 20, "degrees/m")) / 1000.0;
    if (k->has("repeat_mm")) sim.kinematics.repeat_mm = k->at("repeat_mm").number_in(0, 5, "mm");
    if (k->has("repeat_deg"))
      sim.kinematics.repeat_deg = k->at("repeat_deg").number_in(0, 5, "degrees");
  }
  if (const auto m = s.find("motion")) {
    m->only_keys({"speed_mm_s", "speed_deg_s", "settle_s"});
    if (m->has("speed_mm_s"))
      sim.motion.speed_mm_s = m->at("speed_mm_s").number_in(1, 5000, "mm/s");
    if (m->has("speed_deg_s"))
      sim.motion.speed_deg_s = m->at("speed_deg_s").number_in(1, 1000, "degrees/s");
    if (m->has("settle_s")) sim.motion.settle_s = m->at("settle_s").number_in(0, 10, "s");
  }
  if (s.has("time_scale")) sim.time_scale = s.at("time_scale").number_in(0, 10);
  if (s.has("effects")) sim.effects = detail::read_effects(s.at("effects"));
  if (s.has("table")) sim.table = detail::read_table(s.at("table"));
  if (const auto sc = s.find("scatter")) {
    sc->only_keys({"xy_mm", "yaw_deg"});
    if (sc->has("xy_mm")) sim.scatter_mm = sc->at("xy_mm").number_in(0, 200, "mm");
    if (sc->has("yaw_deg")) sim.scatter_deg = sc->at("yaw_deg").number_in(0, 180, "degrees");
  }
  if (s.has("seed")) sim.seed = static_cast<std::uint64_t>(s.at("seed").int_in(0, 1 << 30));
}

}  // namespace

namespace {
CellConfig read_cell(const Node& root, const std::string& path) {
  root.only_keys({"cell_name", "camera", "capture", "detector", "hand_eye", "robot", "hiwin",
                  "strategy", "limits", "recovery", "logging", "check", "sim", "service",
                  "placement", "metrics"});
  CellConfig cfg;
  cfg.source = path;
  cfg.cell_name = detail::read_cell_name(root.find("cell_name"));
  cfg.camera = detail::read_camera(root.at("camera"));
  if (const auto c = root.find("capture")) read_capture(*c, cfg.capture, cfg.camera);
  if (const auto d = root.find("detector")) read_detector(*d, cfg.detector);
  if (const auto h = root.find("hand_eye")) {
    h->only_keys({"tool_T_cam"});
    cfg.tool_T_cam = detail::read_pose(h->at("tool_T_cam"));
  }
  if (const auto r = root.find("robot")) read_robot(*r, cfg.robot);
  if (const auto h = root.find("hiwin")) detail::read_hiwin(*h, cfg.hiwin);
  if (const auto s = root.find("strategy")) read_strategy(*s, cfg);
  if (const auto l = root.find("limits")) read_limits(*l, cfg.limits);
  if (const auto r = root.find("recovery")) read_recovery(*r, cfg.recovery);
  if (const auto l = root.find("logging")) {
    read_logging(*l, cfg.logging);
  }
  if (const auto c = root.find("check")) {
    c->only_keys({"marker", "view_pose", "expected_cam_T_marker", "tolerance"});
    CheckConfig check;
    check.marker = detail::read_marker(c->at("marker"));
    check.view_pose = detail::read_pose(c->at("view_pose"));
    if (c->has("expected_cam_T_marker"))
      check.expected_cam_T_marker = detail::read_matrix_pose(c->at("expected_cam_T_marker"));
    if (const auto t = c->find("tolerance")) {
      t->only_keys({"mm", "deg"});
      if (t->has("mm")) check.tolerance_mm = t->at("mm").number_in(0.001, 100, "mm");
      if (t->has("deg")) check.tolerance_deg = t->at("deg").number_in(0.001, 45, "degrees");
    }
    cfg.check = check;
  }
  if (const auto p = root.find("placement")) {
    p->only_keys({"equal_view", "verify", "tolerance", "learn"});
    auto& pl = cfg.placement;
    if (p->has("equal_view")) pl.equal_view = p->at("equal_view").as_bool();
    if (p->has("verify")) pl.verify = p->at("verify").as_bool();
    if (const auto t = p->find("tolerance")) {
      t->only_keys({"mm", "deg"});
      if (t->has("mm")) pl.tolerance_mm = t->at("mm").number_in(0.01, 50, "mm");
      if (t->has("deg")) pl.tolerance_deg = t->at("deg").number_in(0.01, 45, "degrees");
    }
    if (p->has("learn")) {
      const auto l = p->at("learn");
      pl.learn.enabled = l.as_bool();
      if (pl.learn.enabled && !pl.verify)
        l.fail(
            "true needs verify: true (the offsets it learns are what the look after release "
            "measures)");
    } else if (!pl.verify) {
      pl.learn.enabled = false;  // nothing to learn from
    }
  }
  const auto sim = root.find("sim");
  if (sim) read_sim(*sim, cfg.sim, cfg.camera);
  // The simulated camera sends what the configured capture would (issue 14): MJPG at quality 85
  // unless sim.effects says otherwise, YUYV with its chroma halved across; and it is sharp at 250
  // mm only unless sim.effects says otherwise.
  const auto effects = sim ? sim->find("effects") : std::nullopt;
  const bool yuyv = cfg.capture.pixel_format == "YUYV";
  if (!effects || !effects->has("jpeg_quality"))
    cfg.sim.effects.jpeg_quality = yuyv ? 0 : 85;
  else if (yuyv && cfg.sim.effects.jpeg_quality > 0)
    effects->at("jpeg_quality")
        .fail(fmt::format("{} is not allowed with capture.pixel_format YUYV, whose frames are not "
                          "compressed: 0, or leave it out",
                          cfg.sim.effects.jpeg_quality));
  if (!effects || !effects->has("focus_mm")) cfg.sim.effects.focus_mm = 250.0;
  cfg.sim.effects.yuyv_chroma = yuyv;
  if (const auto s = root.find("service")) {
    s->only_keys({"resume_after_crash"});
    if (s->has("resume_after_crash")) {
      const auto n = s->at("resume_after_crash");
      const std::string v = n.as_string();
      if (v == "automatic")
        cfg.service.resume_after_crash_automatic = true;
      else if (v != "operator")
        n.fail(fmt::format(
            "'{}' is not allowed: operator (nothing moves after a restart until parapick ctl "
            "start) or "
            "automatic (resume after a crash while running, when healthy and nothing is held)",
            v));
    }
  }
  if (const auto m = root.find("metrics")) {
    m->only_keys({"listen"});
    const auto n = m->at("listen");
    cfg.metrics.listen = n.as_string();
    // IPv4 only: the exposer (prometheus-cpp on Debian's civetweb) fails to bind "[::1]:PORT".
    const auto a = common::parse_listen_address(cfg.metrics.listen);
    if (!a || a->host.find(':') != std::string::npos)
      n.fail(fmt::format(
          "'{}' is not allowed: an IPv4 address and a port to serve /metrics on, A.B.C.D:PORT "
          "with PORT 1 to 65535 (e.g. 127.0.0.1:9464); no host name, no bare port, not 0.0.0.0, "
          "no IPv6 (the metrics server cannot bind one); or leave the section out for no metrics",
          cfg.metrics.listen));
  }
  return cfg;
}
}  // namespace

CellConfig load_cell_file(const std::string& path) {
  return read_cell(Node::load_file(path), path);
}

CellConfig load_cell_text(const std::string& name, const std::string& text) {
  return read_cell(Node::load_text(name, text), name);
}

}  // namespace parapick::config
