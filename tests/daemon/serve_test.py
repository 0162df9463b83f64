#!/usr/bin/python3
"""parapick serve under a harness that plays systemd's side (a NOTIFY_SOCKET datagram socket) and
an operator's (parapick ctl, and raw bytes on the control socket). Every wait is bounded.
Usage: serve_test.py PARAPICK SOURCE_DIR [basic|restarts]
The two halves (1-6: one daemon through jobs, signals and reloads; 7-9: kills, restarts and what
the state directory keeps) run as two ctest tests, one per core: under ThreadSanitizer the whole
took 6.4 minutes, the stage's longest test."""
import json, os, shutil, signal, socket, subprocess, sys, tempfile, time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import harness
from harness import check, Serve, event_lines, picks_per_operation

PARAPICK, SRC = sys.argv[1], sys.argv[2]
PART = sys.argv[3] if len(sys.argv) > 3 else "all"
if PART not in ("all", "basic", "restarts"):
    sys.exit(f"serve_test.py: part {PART!r} is not allowed: basic, restarts (or none: all)")
harness.setup(PARAPICK, SRC)
CELL, JOB = harness.CELL, harness.JOB


root = tempfile.mkdtemp(prefix="parapick-serve-test-")
try:
    if PART in ("all", "basic"):
        # 1. systemd's side: READY only once serving, STATUS, a watchdog fed by a health check.
        d = os.path.join(root, "basic"); os.makedirs(d)
        s = Serve(d)
        check("READY=1", s.wait_message("READY=1"), str(s.messages[:3]))
        check("STATUS with READY", any("STATUS=ready" in m for m in s.messages))
        # The journal (stderr) says what the daemon does without -v: the unit passes none.
        err = s.stderr_text()
        check("the journal says where it serves, without -v", "info daemon: serving on " in err, err[-500:])
        time.sleep(1.0)
        s.drain()
        check("WATCHDOG=1 pinged", sum(m == "WATCHDOG=1" for m in s.messages) >= 3, str(len(s.messages)))
        rc, st, _ = s.ctl("status")
        check("ctl status", rc == 0 and st["state"] == "ready" and st["job"] == JOB, str(st))

        # 2. Garbage never stops the daemon.
        check("garbage line", '"ok":false' in s.raw(b"hello there\n") and "not a request" in s.raw(b"[1, 2]\n"))
        check("not JSON", "not JSON" in s.raw(b"{{{\n"))
        check("unknown cmd", "unknown cmd" in s.raw(b'{"cmd": "selfdestruct"}\n'))
        check("oversized request", "request too long" in s.raw(b"x" * 10000))
        check("bad cycles", "not allowed" in s.raw(b'{"cmd": "start", "cycles": -3}\n'))
        check("binary junk", '"ok":false' in s.raw(bytes(range(1, 255)) + b"\n"))
        rc, st, _ = s.ctl("status")
        check("alive after garbage", rc == 0 and st["state"] == "ready")
        rc, _, err = s.ctl("launch")
        check("ctl refuses unknown words", rc == 2 and "not a command" in err, err)
        rc, st, _ = s.ctl("resume")
        check("resume with nothing running is refused", rc == 1 and "no job is running" in st["error"], str(st))

        # 3. A job from start to end; state.json follows it.
        rc, st, _ = s.ctl("start")
        check("ctl start", rc == 0 and st["state"] == "running", str(st))
        st = s.wait_status(lambda x: x.get("state") == "ready" and x.get("progress", {}).get("succeeded") == 3)
        check("job done", st is not None)
        check("state.json done", s.state().get("phase") == "done" and s.state().get("schema") == "parapick.state/1", str(s.state()))
        s.drain()
        check("STATUS on the way", any(m.startswith("STATUS=running") for m in s.messages), str(s.messages[-5:]))

        # 4. pause and resume between operations.
        rc, st, _ = s.ctl("start", "3")
        s.ctl("pause")
        st = s.wait_status(lambda x: x.get("state") == "paused" and x.get("holding_at_boundary") is True, 300)
        check("paused", st is not None)
        done_at_pause = (st or {}).get("progress", {}).get("succeeded", -1)
        time.sleep(0.5)
        check("nothing runs while paused", s.status().get("progress", {}).get("succeeded") == done_at_pause)
        check("resume", s.ctl("resume")[0] == 0)
        st = s.wait_status(lambda x: x.get("state") == "ready" and x.get("progress", {}).get("succeeded") == 9)
        check("3 cycles done after resume", st is not None, str(s.status()))

        # stop: the operation under way finishes, nothing is left held, a plan for `start`.
        # Thirty cycles, so that a poll sees the job under way: with moves that take no time, three
        # could end between two polls, and the wait then ran out its 300 s and an abort of an idle
        # daemon passed (CI: serve_basic took 339 s).
        def under_way(x):
            return x.get("state") == "running" and x.get("progress", {}).get("phase") in ("started", "holding")

        s.ctl("start", "30")
        check("stop: the job is under way", s.wait_status(under_way, 300) is not None, str(s.status()))
        rc, st, _ = s.ctl("stop")
        check("ctl stop", rc == 0 and st["state"] == "stopping", str(st))
        st = s.wait_status(lambda x: x.get("state") == "ready", 300)
        check("stop: ended early", st is not None and "stopped" in st.get("detail", "") and st["progress"]["succeeded"] < 90, str(st))
        check("stop: nothing held", s.state().get("phase") in ("stopped", "done"), str(s.state()))
        # abort: STOP now and the latch; reset clears it (the fault tests: safety_test.py).
        s.ctl("start", "30")
        check("abort: the job is under way", s.wait_status(under_way, 300) is not None, str(s.status()))
        rc, st, _ = s.ctl("abort")
        check("ctl abort", rc == 0 and st["latched"] is True, str(st))
        st = s.wait_status(lambda x: x.get("state") in ("ready", "awaiting_operator"), 300)
        check("abort: ended, latched", st is not None and st["latched"] is True, str(st))
        check("abort: reset", s.ctl("reset")[0] == 0 and s.status().get("latched") is False)
        if st and st["state"] == "awaiting_operator":  # aborted with a part in the gripper
            s.ctl("ack", "skip")  # the job goes on with the next operation: stop it there
            s.ctl("stop")
            s.wait_status(lambda x: x.get("state") == "ready", 300)

        # 5. load: a bad job is refused and the old one kept; SIGHUP with a broken file keeps the old one.
        bad = os.path.join(d, "bad.yaml")
        open(bad, "w").write("markers: [\n")
        rc, st, _ = s.ctl("load", bad)
        check("bad job refused", rc == 1 and "bad.yaml" in st["error"], str(st))
        check("old job kept", s.status()["job"] == JOB)
        mine = os.path.join(d, "job.yaml")
        shutil.copy(JOB, mine)
        rc, st, _ = s.ctl("load", mine)
        check("load a job", rc == 0 and st["job"] == mine, str(st))
        open(mine, "w").write("sequence: [oops\n")
        s.p.send_signal(signal.SIGHUP)
        check("SIGHUP with a broken job: refused", s.wait_message("STATUS=reload refused"))
        rc, st, _ = s.ctl("start")
        st = s.wait_status(lambda x: x.get("state") == "ready" and x.get("progress", {}).get("succeeded") == 3)
        check("the old job still runs after a refused reload", st is not None)
        shutil.copy(JOB, mine)
        s.p.send_signal(signal.SIGHUP)
        check("SIGHUP with a good file: reloaded", s.wait_message("STATUS=reloaded"))

        # 5b. SIGHUP during a job applies at the next cycle boundary: the cycles after it run the new job.
        two = open(JOB).read().replace("  - {part: green_block, target: slot_green}\n", "")
        check("the two-operation job differs", two != open(JOB).read())
        # The job is held paused while the file changes: with moves that take no time, a wait for any
        # "holding" could see the last cycle's (CI did), and then no cycle was left to run the new job.
        logged = len(event_lines(d))
        s.messages.clear()
        # Six cycles, though the pause is sent at once: on a loaded machine (CI's two cores under the
        # sanitizer stages) three cycles of a dry run once ended before the pause reached the daemon.
        cycles = 6
        rc, _, err = s.ctl("start", str(cycles))
        check("SIGHUP mid-job: started", rc == 0, err)
        rc, _, err = s.ctl("pause")
        check("SIGHUP mid-job: the pause is taken", rc == 0, err)
        st = s.wait_status(lambda x: x.get("state") == "paused" and x.get("holding_at_boundary") is True, 300)
        paused_in = (st or {}).get("progress", {}).get("cycle", 99)
        # Paused after a cycle's last operation: the next cycle was set up (its files taken) before
        # the pause held it at its first operation, which the progress does not show yet.
        if (st or {}).get("progress", {}).get("operation") == 2:
            paused_in += 1
        check("SIGHUP mid-job: paused before the last cycle", paused_in < cycles - 1, str(st))
        open(mine, "w").write(two)
        s.p.send_signal(signal.SIGHUP)
        # The signal is handled on the daemon's own thread: resuming before it is taken would race it.
        check("SIGHUP mid-job: the reload is pending", s.wait_message("STATUS=reload pending"))
        check("SIGHUP mid-job: resume", s.ctl("resume")[0] == 0)
        st = s.wait_status(lambda x: x.get("state") == "ready", 600)
        check("SIGHUP mid-job: reloaded during the job", st is not None and any("STATUS=reloaded" in m for m in s.messages)
              and st.get("detail") == "job done", str(st))
        picks = picks_per_operation(d, logged)
        old_cycles = range(paused_in + 1)  # the cycle it paused in ends as it began
        check("SIGHUP mid-job: the cycles up to the pause ran the old job, the rest the new one",
              st is not None and st["progress"]["succeeded"] == 3 * len(old_cycles) + 2 * (cycles - len(old_cycles))
              and all((c, 2) in picks for c in old_cycles) and all((c, 2) not in picks and (c, 1) in picks
                                                                   for c in range(len(old_cycles), cycles)),
              f"paused in cycle {paused_in}: {st} {sorted(picks)}")
        shutil.copy(JOB, mine)
        s.messages.clear()  # the reload of 5b said "reloaded" too
        s.p.send_signal(signal.SIGHUP)
        check("reloaded back", s.wait_message("STATUS=reloaded"))

        # 6. SIGTERM in the middle of a job: the abort path (STOP now, see safety_test.py), exit 0.
        s.ctl("start", "30")
        check("SIGTERM: the job holds a part", s.wait_status(lambda x: x.get("state") == "running" and
                                                               x.get("progress", {}).get("phase") == "holding", 300) is not None)
        rc = s.stop(signal.SIGTERM)
        check("SIGTERM: exit 0", rc == 0, str(rc))
        check("STOPPING=1", any("STOPPING=1" in m for m in s.messages))
        st = s.state()
        check("SIGTERM: the job ended as aborted (or waits for the operator)", st.get("phase") in ("aborted", "awaiting_operator"),
              str(st))
        check("SIGTERM: socket removed", not os.path.exists(s.sock))

    if PART in ("all", "restarts"):
        # Scenarios 7 and 8 kill the daemon in a given phase, found by polling state.json. With
        # moves that take no time a phase can pass between two polls (it did, beside serve_basic):
        # here moves take 0.3 of their real time.
        SLOW = os.path.join(root, "slow-cell.yaml")
        with open(CELL) as f:
            cell_text = f.read()
        check("the shipped cell's sim moves take no time", "  time_scale: 0 " in cell_text)
        with open(SLOW, "w") as f:
            f.write(cell_text.replace("  time_scale: 0 ", "  time_scale: 0.3 "))
        # 7. SIGKILL while an operation looks for its part (those before it placed), restart:
        # resumes at that operation, and no part is picked twice. Any operation after the first
        # will do: a poll can miss one operation's window on a loaded machine (CI once caught
        # cycle 1's third operation instead of cycle 0's), and the next one is as good.
        d = os.path.join(root, "kill"); os.makedirs(d)
        s = Serve(d, cell=SLOW)
        s.wait_message("READY=1")
        s.ctl("start", "2")

        def looking_not_first(st):
            return st.get("phase") == "started" and (st.get("cycle"), st.get("operation")) not in ((0, 0), (None, None))

        end = time.time() + 300
        while time.time() < end:
            if looking_not_first(s.state()):  # one read: the keys of one moment
                break
            s.drain()
            time.sleep(0.002)
        s.stop(signal.SIGKILL)
        before = s.state()
        check("killed while an operation after the first looks for its part", looking_not_first(before), str(before))
        at = (before.get("cycle"), before.get("operation"))
        # The rest runs at full speed: only the kill needed slow moves (the cell's sim section is
        # not part of what a resume checks), and at 0.3 it was 28 s of this test.
        s = Serve(d, cell=CELL)
        check("restart: READY", s.wait_message("READY=1"))
        st = s.wait_status(lambda x: x.get("state") == "ready", 60)
        check("restart: ready with a resume plan, not running", st is not None and
              st.get("resume_plan") == {"cycle": at[0], "operation": at[1], "action": "start"}, str(st))
        rc, st, _ = s.ctl("start")
        check("restart: ctl start resumes", rc == 0 and f"from cycle {at[0]}, operation {at[1]}" in st.get("detail", ""), str(st))
        st = s.wait_status(lambda x: x.get("state") == "ready" and x.get("detail") == "job done", 300)
        check("restart: the job resumed and finished", st is not None, str(s.status()))
        picks = picks_per_operation(d)
        check("every operation picked exactly once", sorted(picks) == [(c, o) for c in range(2) for o in range(3)] and set(picks.values()) == {1},
              str(picks))
        s.stop()

        # 8. SIGKILL with a part in the gripper: the restart refuses to move and asks; ack skip goes on.
        d = os.path.join(root, "holding"); os.makedirs(d)
        s = Serve(d, cell=SLOW)
        s.wait_message("READY=1")
        # Three cycles, and a kill while holding in any but the last operation: skipping the last one
        # ends the job without "job done" (CI once polled past the first two holds of a one-cycle job).
        s.ctl("start", "3")

        def holding_not_last(st):
            return st.get("phase") == "holding" and (st.get("cycle"), st.get("operation")) != (2, 2)

        end = time.time() + 300
        while time.time() < end and not holding_not_last(s.state()):
            s.drain()
            time.sleep(0.002)
        s.stop(signal.SIGKILL)
        held = s.state()  # what the restart will find
        check("killed while holding, before the last operation", holding_not_last(held), str(held))
        # A restart without a job still refuses to move: load, then start, are not enough.
        s = Serve(d, job=None, cell=CELL)
        s.wait_message("READY=1")
        st = s.wait_status(lambda x: x.get("state") == "awaiting_operator", 120)
        check("restart without a job: awaits the operator", st is not None and held.get("part", "?") in st.get("detail", ""),
              str(s.status()))
        s.ctl("load", JOB)
        rc, st, _ = s.ctl("start")
        check("restart without a job: load then start is refused", rc == 1 and "operator decision" in st.get("error", ""), str(st))
        s.stop()
        s = Serve(d, cell=CELL)
        s.wait_message("READY=1")
        st = s.wait_status(lambda x: x.get("state") == "awaiting_operator", 120)
        check("restart asks the operator", st is not None and held.get("part", "?") in st.get("detail", ""), str(s.status()))
        rc, st, _ = s.ctl("start")
        check("no start before the decision", rc == 1 and "operator decision" in st["error"], str(st))
        rc, st, _ = s.ctl("ack", "maybe")
        check("ack needs retry or skip", rc == 2 or (rc == 1 and "not allowed" in st.get("error", "")), str(st))
        rc, st, _ = s.ctl("ack", "skip")
        check("ack skip", rc == 0, str(st))
        st = s.wait_status(lambda x: x.get("state") == "ready" and x.get("detail") == "job done", 300)
        check("went on with the next operation", st is not None, str(s.status()))
        picks = picks_per_operation(d)
        # The pick event of the held part may or may not have reached the log before the kill; after the
        # restart it must not be picked again.
        check("the held part was not picked again", picks.get((held["cycle"], held["operation"]), 0) <= 1, str(picks))
        after_held = [(c, o) for c in range(3) for o in range(3) if (c, o) > (held["cycle"], held["operation"])]
        check("the rest of the job ran", all(picks.get(k) == 1 for k in after_held), str(picks))
        s.stop()

        # 9. Learned first-move corrections (strategy fast) are kept in the state directory: after a
        # restart the first alignments use them.
        d = os.path.join(root, "learned"); os.makedirs(d)
        learning_cell = CELL
        with open(CELL) as f:
            text = f.read()
        check("learned: the shipped cell learns the first move", "learn: {enabled: true" in text)
        s = Serve(d, cell=learning_cell)
        s.wait_message("READY=1")
        s.ctl("start", "4")
        st = s.wait_status(lambda x: x.get("state") == "ready" and x.get("detail") == "job done", 300)
        check("learned: four cycles done", st is not None, str(s.status()))
        s.stop()
        try:
            saved = json.load(open(os.path.join(d, "corrections.json")))
        except (OSError, ValueError) as e:
            saved = {"error": str(e)}
        check("learned: corrections.json holds pick and place of each station",
              saved.get("schema") == "parapick.corrections/2" and len(saved.get("corrections", {})) == 6
              and all(len(c.get("samples", [])) == 4 for c in saved.get("corrections", {}).values()), str(saved)[:300])
        try:
            placements = json.load(open(os.path.join(d, "placements.json")))
        except (OSError, ValueError) as e:
            placements = {"error": str(e)}
        check("learned: placements.json holds the offsets seen at each target (on by default)",
              placements.get("schema") == "parapick.placements/1"
              and sorted(placements.get("placements", {})) == ["place/slot_blue/blue_block", "place/slot_green/green_block",
                                                               "place/slot_red/red_block"], str(placements)[:300])
        # Each sample with the tool's turns at the grasp and the release: [x, y, yaw, pick, place].
        samples = [e for p in placements.get("placements", {}).values() for e in p.get("errors", [])]
        check("learned: each placement sample keeps the tool's turns at the grasp and the release",
              samples and all(len(e) == 5 for e in samples), str(samples)[:300])
        logged = len(event_lines(d))
        s = Serve(d, cell=learning_cell)
        s.wait_message("READY=1")
        s.ctl("start")
        st = s.wait_status(lambda x: x.get("state") == "ready" and x.get("detail") == "job done", 300)
        check("learned: the job after the restart is done", st is not None, str(s.status()))
        aligned = [e for e in map(json.loads, event_lines(d)[logged:]) if e.get("kind") == "aligned"]
        check("learned: after the restart every alignment used the correction learned before it",
              len(aligned) == 6 and all(e.get("correction", {}).get("samples", 0) >= 4 for e in aligned),
              str([(e.get("part"), e.get("phase"), e.get("correction", {}).get("samples")) for e in aligned]))
        placed = [e for e in map(json.loads, event_lines(d)[logged:]) if e.get("kind") == "placed"]
        check("learned: after the restart every release used the offsets seen before it",
              len(placed) == 3 and all(e.get("placement_correction", {}).get("samples", 0) >= 4 for e in placed),
              str([(e.get("part"), e.get("placement_correction")) for e in placed]))
        s.stop()
finally:
    shutil.rmtree(root, ignore_errors=True)

sys.exit(harness.finish("serve" if PART == "all" else f"serve {PART}"))
