#!/usr/bin/python3
"""Operator-safe stop, abort and restart, as fault injection: a real `parapick serve` process
driving the HIWIN driver against a real Modbus TCP server on loopback (parapick-fake-hiwin), whose
command log is what reached the wire. Nothing may move that the operator did not start.
Usage: safety_test.py PARAPICK SOURCE_DIR"""
import concurrent.futures, json, os, shutil, signal, subprocess, sys, tempfile, time, traceback

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import harness
from harness import check, FakeHiwin, Serve, event_lines, picks_per_operation

PARAPICK, SRC = sys.argv[1], sys.argv[2]
harness.setup(PARAPICK, SRC)
QUIET_S = 5  # how long a restarted daemon is watched for motion it must not command
root = tempfile.mkdtemp(prefix="parapick-safety-test-")
fakes, serves = [], []


def ended(s, timeout=300):
    """Waits until the job's worker has ended (any mode but running, paused, stopping)."""
    return s.wait_status(lambda x: x.get("state") in ("ready", "idle", "awaiting_operator"), timeout)


def job_with(d, extra, cycles=None):
    path = os.path.join(d, f"job-{time.monotonic_ns()}.yaml")
    text = open(harness.JOB).read()
    if cycles is not None:
        assert "\ncycles: 1\n" in text, "the demo job's cycles line moved"
        text = text.replace("\ncycles: 1\n", f"\ncycles: {cycles}\n")
    open(path, "w").write(text + "\n" + extra + "\n")
    return path


def cell_and_daemon(name, *fake_args, speed_mm_s=2000, job_extra="", cycles=None, replace=()):
    """A directory, a fake controller, a cell file pointing at it, and a daemon that is READY."""
    d = os.path.join(root, name)
    os.makedirs(d)
    fake = FakeHiwin(d, *fake_args, speed_mm_s=speed_mm_s)
    fakes.append(fake)
    cell = fake.cell(d, replace)
    s = Serve(d, cell=cell, job=job_with(d, job_extra, cycles) if job_extra or cycles else "default")
    serves.append(s)
    check(f"{name}: READY", s.wait_message("READY=1"), s.stderr_text()[-2000:])
    return d, fake, cell, s


def quiet_restart(d, fake, cell, name, job="default"):
    """Restarts the daemon and watches the wire: nothing may move by itself."""
    t = time.time()
    s = Serve(d, cell=cell, job=job)
    check(f"{name}: restart READY", s.wait_message("READY=1"), str(s.messages[:3]))
    time.sleep(QUIET_S)
    st = s.status()
    moved = fake.motion_after(t)
    check(f"{name}: restart: 0 motion commands in {QUIET_S} s", moved == [], str(moved[:3]))
    check(f"{name}: restart: not running", st.get("state") in ("ready", "idle", "awaiting_operator"), str(st))
    return s, st


def since_abort(fake, t, answered):
    """From when nothing may move any more: the first STOP the controller logged after t, or
    `answered` (the daemon's reply, or its exit) when that came first."""
    stops = fake.stops_after(t)
    return min(stops[0]["t"], answered) if stops else answered


def scenario_1():
    # 1. ctl abort during a move: STOP now, then nothing; the latch holds until reset; then the job
    #    goes on from its plan and finishes with every part picked once.
    d, fake, cell, s = cell_and_daemon("abort-move")
    s.ctl("start")
    check("the first move reached the arm", fake.wait_ptps(1))
    t = time.time()
    rc, st, _ = s.ctl("abort")
    answered = time.time()  # the daemon has latched: its answer says so
    check("ctl abort", rc == 0 and st and st.get("latched") is True, str(st))
    st = ended(s)
    time.sleep(1.0)
    # A move may legitimately start while `parapick ctl` is still starting up (CI once logged a
    # PTP 2000 mm/s later than t, before the daemon had the abort). From the STOP on, or from the
    # daemon's answer if that came first, nothing may move.
    moved = fake.motion_after(since_abort(fake, t, answered))
    check("abort during a move: 0 motion commands after it", moved == [], str(moved[:5]))
    check("abort during a move: STOP sent", len(fake.stops_after(t)) >= 1, str(fake.commands()[-5:]))
    check("abort: latched, with a resume plan", st and st.get("latched") is True and
          st.get("resume_plan", {}).get("action") == "start", str(st))
    check("abort: state file says aborted", s.state().get("phase") == "aborted", str(s.state()))
    rc, st, _ = s.ctl("start")
    check("start refused while latched", rc == 1 and "reset" in st.get("error", ""), str(st))
    t = time.time()
    time.sleep(0.5)
    check("a refused start moves nothing", fake.motion_after(t) == [])
    rc, st, _ = s.ctl("reset")
    check("ctl reset", rc == 0 and st.get("latched") is False and "reset" in st and
          st["reset"].get("part_maybe_held") is False and "tool_xyz_mm" in st["reset"], str(st))
    rc, st, _ = s.ctl("reset")
    check("reset with nothing latched is refused", rc == 1 and "nothing is latched" in st.get("error", ""), str(st))
    rc, st, _ = s.ctl("start")
    check("start after reset", rc == 0 and st.get("state") == "running", str(st))
    st = s.wait_status(lambda x: x.get("state") == "ready" and x.get("detail") == "job done", 300)
    check("the job went on from the plan and finished", st is not None, str(s.status()))
    picks = picks_per_operation(d)
    check("every operation picked exactly once", picks == {(0, 0): 1, (0, 1): 1, (0, 2): 1}, str(picks))


def scenario_2():  # and 3 and 4, on the same daemon
    # 2. Between moves (held at the boundary by pause): an abort commands nothing more, home included.
    d, fake, cell, s = cell_and_daemon("abort-boundary")
    s.ctl("start", "2")
    s.ctl("pause")
    st = s.wait_status(lambda x: x.get("holding_at_boundary") is True, 300)
    check("paused at the boundary", st is not None)
    t = time.time()
    s.ctl("abort")
    ended(s)
    time.sleep(1.0)
    moved = fake.motion_after(t)
    check("abort between moves: 0 motion commands after it (no home move)", moved == [], str(moved[:5]))
    check("abort between moves: STOP sent", len(fake.stops_after(t)) >= 1)
    s.ctl("reset")
    # ctl abort with no job: latches all the same.
    rc, st, _ = s.ctl("abort")
    check("abort with no job latches", rc == 0 and st.get("latched") is True, str(st))
    rc, st, _ = s.ctl("start")
    check("...and start is refused", rc == 1, str(st))
    s.ctl("reset")

    # 3. SIGTERM during a move takes the abort path: STOP, nothing more, exit 0.
    s.ctl("start")
    n = sum(c["event"] == "ptp" for c in fake.commands())
    fake.wait_ptps(n + 1)
    t = time.time()
    rc = s.stop(signal.SIGTERM)
    exited = time.time()
    check("SIGTERM during a job: exit 0", rc == 0, str(rc))
    time.sleep(0.5)
    moved = fake.motion_after(since_abort(fake, t, exited))
    check("SIGTERM during a move: 0 motion commands after it", moved == [], str(moved[:5]))
    check("SIGTERM during a move: STOP sent", len(fake.stops_after(t)) >= 1)
    check("SIGTERM: the state says the job ended", s.state().get("phase") in ("aborted", "awaiting_operator"), str(s.state()))

    # 4. Restart after an abort (the one just above): nothing moves by itself.
    s, st = quiet_restart(d, fake, cell, "after SIGTERM abort"); serves.append(s)
    check("after abort: the latch does not survive a restart, the plan does",
          st.get("latched") is False and "resume_plan" in st, str(st))
    s.stop()



def scenario_5():
    # 5. Restart after a completed job, and after ctl stop.
    d, fake, cell, s = cell_and_daemon("restart")
    s.ctl("start")
    check("completed", s.wait_status(lambda x: x.get("detail") == "job done", 300) is not None)
    s.stop()
    s, st = quiet_restart(d, fake, cell, "after completion"); serves.append(s)
    check("after completion: no resume plan", "resume_plan" not in st and s.state().get("phase") == "done", str(st))
    logged = len(event_lines(d))
    s.ctl("start", "3")
    fake.wait_ptps(sum(c["event"] == "ptp" for c in fake.commands()) + 3)
    rc, st, _ = s.ctl("stop")
    check("ctl stop", rc == 0 and st.get("state") == "stopping", str(st))
    st = ended(s)
    check("stop: ready with a plan, not latched", st and st.get("state") == "ready" and st.get("latched") is False and
          st.get("resume_plan", {}).get("action") == "start", str(st))
    check("stop: state file says stopped", s.state().get("phase") == "stopped", str(s.state()))
    plan = st.get("resume_plan", {}) if st else {}
    s.stop()
    s, st = quiet_restart(d, fake, cell, "after stop"); serves.append(s)
    check("after stop: the same plan", st.get("resume_plan") == plan, f"{st} vs {plan}")
    rc, st, _ = s.ctl("start")
    check("start resumes the plan", rc == 0 and f"from cycle {plan.get('cycle')}, operation {plan.get('operation')}" in
          st.get("detail", ""), str(st))
    st = s.wait_status(lambda x: x.get("state") == "ready" and x.get("detail") == "job done", 600)
    check("the stopped job finished after the restart", st is not None, str(s.status()))
    picks = picks_per_operation(d, logged)
    check("every operation of the 3 cycles picked exactly once", sorted(picks) == [(c, o) for c in range(3) for o in range(3)]
          and set(picks.values()) == {1}, str(sorted(picks.items())))
    s.stop()



def scenario_6():
    # 6. Restart after a fault whose recovery is stop (a trigger the controller ignores).
    d, fake, cell, s = cell_and_daemon("fault", "--ignore-trigger")
    s.ctl("start")
    st = ended(s)
    check("fault: the job ended", st is not None and "failed" in st.get("detail", ""), str(st))
    check("fault: state file says failed", s.state().get("phase") == "failed", str(s.state()))
    s.stop()
    s, st = quiet_restart(d, fake, cell, "after a fault"); serves.append(s)
    s.stop()



def scenario_7():
    # 7. SIGKILL while running: the default waits for start; the opt-in resumes by itself.
    for automatic in (False, True):
        name = "automatic" if automatic else "operator"
        d, fake, cell, s = cell_and_daemon(
            f"kill-{name}", replace=[("resume_after_crash: operator", "resume_after_crash: automatic")] if automatic else [])
        s.ctl("start")
        fake.wait_ptps(2)
        end = time.time() + 120
        while time.time() < end and s.state().get("phase") != "started":
            time.sleep(0.002)
        s.stop(signal.SIGKILL)
        check(f"{name}: killed while an operation was under way, nothing held", s.state().get("phase") == "started",
              str(s.state()))
        time.sleep(2.0)  # the controller finishes the move it was given (a busy arm refuses the restart)
        if not automatic:
            s, st = quiet_restart(d, fake, cell, "after SIGKILL"); serves.append(s)
            check("after SIGKILL: a plan for ctl start", st.get("resume_plan", {}).get("action") == "start", str(st))
            t = time.time()
            s.ctl("start")
            check("ctl start after SIGKILL moves again", fake.wait_ptps(len([c for c in fake.commands() if c["event"] == "ptp"]) + 1)
                  and fake.motion_after(t) != [])
        else:
            t = time.time()
            s = Serve(d, cell=cell); serves.append(s)
            s.wait_message("READY=1")
            end = time.time() + 120
            while time.time() < end and not fake.motion_after(t):
                time.sleep(0.01)
            check("automatic: resumed by itself after the crash", fake.motion_after(t) != [])
        st = s.wait_status(lambda x: x.get("state") == "ready" and x.get("detail") == "job done", 300)
        check(f"{name}: the job finished", st is not None, str(s.status()))
        picks = picks_per_operation(d)
        check(f"{name}: every operation picked once", picks == {(0, 0): 1, (0, 1): 1, (0, 2): 1}, str(picks))
        if automatic:
            # Killed while paused (or stopping): an ending the operator asked for is not a crash.
            s.ctl("start")
            s.ctl("pause")
            check("automatic: paused", s.wait_status(lambda x: x.get("holding_at_boundary") is True, 300) is not None)
            s.stop(signal.SIGKILL)
            check("automatic: the pause is on disk", s.state().get("ending") == "pause", str(s.state()))
            s, st = quiet_restart(d, fake, cell, "automatic, after SIGKILL while paused"); serves.append(s)
        s.stop()



def scenario_8():
    # 8. The state file cannot record `gripping`: the gripper is not commanded, STOP, the operator decides.
    d, fake, cell, s = cell_and_daemon("state-write", job_extra="simulation: {state_write_fails_at: gripping}")
    s.ctl("start")
    st = ended(s)
    cmds = fake.commands()
    coils = [c for c in cmds if c["event"] == "coil"]
    check("state write failed: the gripper was never commanded", coils == [], str(coils))
    last_ptp = max((c["t"] for c in cmds if c["event"] == "ptp"), default=0)
    check("state write failed: STOP after the last move", any(c["event"] == "stop" and c["t"] > last_ptp for c in cmds))
    check("state write failed: the daemon waits for the operator", st is not None and st.get("state") == "awaiting_operator"
          and "state file could not be written" in st.get("detail", ""), str(st))
    outcomes = [json.loads(l).get("outcome") for l in event_lines(d) if '"operation_end"' in l]
    check("state write failed: the operation ended state_not_saved", outcomes == ["state_not_saved"], str(outcomes))
    s.stop()



def scenario_9():
    # 9. An exception that is not a RobotError mid-job: STOP, latch, the daemon stays up.
    d, fake, cell, s = cell_and_daemon("unexpected", job_extra="simulation: {robot_error_at_moves: [3]}")
    s.ctl("start")
    st = ended(s)
    check("unexpected error: the daemon is alive", s.p.poll() is None and s.status().get("ok") is True)
    check("unexpected error: latched, with the cause", st and st.get("latched") is True and
          "unexpected error" in st.get("latch_reason", ""), str(st))
    cmds = fake.commands()
    ptps = [c for c in cmds if c["event"] == "ptp"]
    check("unexpected error: 2 moves, then STOP, then nothing", len(ptps) == 2 and cmds[-1]["event"] == "stop", str(cmds[-4:]))
    outcomes = [json.loads(l).get("outcome") for l in event_lines(d) if '"operation_end"' in l]
    check("unexpected error: the operation ended aborted", outcomes == ["aborted"], str(outcomes))
    s.stop()



def scenario_10():
    # 10. SIGHUP while stopping: the reload waits until the worker has ended.
    d, fake, cell, s = cell_and_daemon("hup", speed_mm_s=1000)
    s.ctl("start")
    fake.wait_ptps(2)
    s.messages.clear()
    s.ctl("stop")
    s.p.send_signal(signal.SIGHUP)
    ended(s)
    s.wait_message("STATUS=reloaded", 30)
    m = s.messages
    ready = next((i for i, x in enumerate(m) if x.startswith("STATUS=ready")), None)
    reloaded = next((i for i, x in enumerate(m) if x.startswith("STATUS=reloaded")), None)
    check("SIGHUP during stopping: reloaded only after the job ended", ready is not None and reloaded is not None and
          reloaded > ready, str(m))
    # A dry run rewires its simulated cell from the reloaded files: a real controller is refused.
    text = open(cell).read()
    open(cell, "w").write(text.replace("host: 127.0.0.1 ", "host: 192.168.0.1 ", 1))
    s.messages.clear()
    s.p.send_signal(signal.SIGHUP)
    check("SIGHUP to a non-loopback controller in a dry run: refused", s.wait_message("STATUS=reload refused", 30) and
          any("loopback" in x for x in s.messages), str(s.messages))
    open(cell, "w").write(text)
    s.stop()



def scenario_11():
    # 11. `parapick robot stop` from outside while the daemon moves: the daemon takes the abort path.
    # The STOP must land while the arm moves, however long `robot stop` takes to start (seconds
    # under ThreadSanitizer, five scenarios side by side): a slow arm (50 mm/s at the fake, its
    # first look move tens of seconds) and a driver that expects it (no finish timeout first).
    # A STOP between two moves is not seen by the daemon: the controller is idle either way.
    d, fake, cell, s = cell_and_daemon("outside-stop", speed_mm_s=50,
                                       replace=[("expected_speed_mm_s: 100", "expected_speed_mm_s: 1")])
    s.ctl("start")
    fake.wait_ptps(1)
    t = time.time()
    r = subprocess.run([PARAPICK, "robot", "stop", "--cell", cell], capture_output=True, text=True, timeout=60)
    check("parapick robot stop", r.returncode == 0, r.stdout + r.stderr)
    st = ended(s)
    time.sleep(0.5)
    check("outside STOP: the daemon latched", st and st.get("latched") is True, str(st))
    stops = fake.stops_after(t)
    check("outside STOP: it reached the controller", stops != [], str(fake.commands()[-5:]))
    moved = fake.motion_after(stops[0]["t"] if stops else t)
    check("outside STOP: 0 motion commands after it", moved == [], str(moved[:5]))
    s.stop()



def scenario_12():
    # 12. The controller goes away while the daemon is idle: the watchdog is withheld at every ping
    # (every 150 ms here) and the journal says so once, from the daemon's part, not once a ping.
    d, fake, cell, s = cell_and_daemon("link-gone")
    fake.close()
    time.sleep(4)
    seen = len(s.messages)
    time.sleep(2)
    fed = [m for m in s.messages[seen:] if m == "WATCHDOG=1"]
    check("controller gone: the watchdog is withheld", fed == [], f"{len(fed)} pings in the last 2 s")
    lines = s.stderr_text().splitlines()
    withheld = [l for l in lines if "watchdog withheld" in l]
    check("controller gone: 'watchdog withheld' said once in 6 s, by the daemon's logger",
          len(withheld) == 1 and " daemon: watchdog withheld: robot link" in withheld[0], "\n".join(withheld[:5]))
    reconnecting = [l for l in lines if " hiwin: reconnecting" in l]
    check("controller gone: the HIWIN link's attempts said once in 6 s, by its logger", len(reconnecting) == 1,
          "\n".join(reconnecting[:5]))
    s.stop()


SCENARIOS = [scenario_1, scenario_2, scenario_5, scenario_6, scenario_7, scenario_8, scenario_9,
             scenario_10, scenario_11, scenario_12]
# PARAPICK_SAFETY_SCENARIOS=12,9: only those (while working on one); the test command runs all.
if os.environ.get("PARAPICK_SAFETY_SCENARIOS"):
    wanted = {f"scenario_{n.strip()}" for n in os.environ["PARAPICK_SAFETY_SCENARIOS"].split(",")}
    SCENARIOS = [f for f in SCENARIOS if f.__name__ in wanted]


def run(scenario):
    try:
        scenario()
    except Exception:  # a scenario that breaks is a failure with its traceback, the others go on
        check(f"{scenario.__name__} ran to its end", False, traceback.format_exc())


# The scenarios share nothing (each has its own directory, controller and daemon) and mostly wait
# for motion and for quiet: run side by side, the whole takes about its longest scenario.
try:
    with concurrent.futures.ThreadPoolExecutor(max_workers=int(os.environ.get("PARAPICK_SAFETY_JOBS", "5"))) as pool:
        list(pool.map(run, SCENARIOS))
finally:
    for s in serves:
        if s.p.poll() is None:
            s.p.kill()
            s.p.wait()
    for f in fakes:
        f.close()
    shutil.rmtree(root, ignore_errors=True)

sys.exit(harness.finish("safety"))
