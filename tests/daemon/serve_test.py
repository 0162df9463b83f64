#!/usr/bin/python3
"""parapick serve under a harness that plays systemd's side (a NOTIFY_SOCKET datagram socket) and
an operator's (parapick ctl, and raw bytes on the control socket). Every wait is bounded.
Usage: serve_test.py PARAPICK SOURCE_DIR"""
import json, os, shutil, signal, socket, subprocess, sys, tempfile, time

PARAPICK, SRC = sys.argv[1], sys.argv[2]
CELL, JOB = f"{SRC}/config/cell.yaml", f"{SRC}/config/jobs/demo.yaml"
passed = failed = 0


def check(name, ok, detail=""):
    global passed, failed
    if ok:
        passed += 1
    else:
        failed += 1
        print(f"FAILED: {name} {detail}")


class Serve:
    """One daemon with its own notify socket, control socket, state and log directory."""

    def __init__(self, d, job=JOB, watchdog_usec=300000):
        self.d = d
        self.sock = os.path.join(d, "ctl.sock")
        self.notify_path = os.path.join(d, f"notify-{time.monotonic_ns()}.sock")
        self.notify = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
        self.notify.bind(self.notify_path)
        self.notify.setblocking(False)
        self.messages = []
        env = dict(os.environ, NOTIFY_SOCKET=self.notify_path, WATCHDOG_USEC=str(watchdog_usec))
        args = [PARAPICK, "serve", "--cell", CELL, "--dry-run", "--socket", self.sock, "--state-dir", d, "--log-dir", d]
        if job:
            args += ["--job", job]
        self.err = open(os.path.join(d, "serve.err"), "a")
        self.p = subprocess.Popen(args, env=env, stderr=self.err, stdout=subprocess.DEVNULL)

    def drain(self):
        while True:
            try:
                self.messages.append(self.notify.recv(4096).decode())
            except BlockingIOError:
                return

    def wait_message(self, text, timeout=60):
        end = time.time() + timeout
        while time.time() < end:
            self.drain()
            if any(text in m for m in self.messages):
                return True
            time.sleep(0.02)
        return False

    def ctl(self, *words, timeout=20):
        self.drain()  # as systemd does: read every notification promptly
        r = subprocess.run([PARAPICK, "ctl", "--socket", self.sock, *words], capture_output=True, text=True, timeout=timeout)
        try:
            return r.returncode, json.loads(r.stdout) if r.stdout.strip() else None, r.stderr
        except json.JSONDecodeError:
            return r.returncode, None, r.stdout + r.stderr

    def status(self):
        # Straight on the socket: polling through a new ctl process each time would load the
        # machine (much so under the sanitizers) more than the daemon does.
        self.drain()
        try:
            return json.loads(self.raw(b'{"cmd": "status"}\n'))
        except (OSError, json.JSONDecodeError):
            return {}

    def wait_status(self, pred, timeout=300):  # generous: the sanitizer build is several times slower
        end = time.time() + timeout
        while time.time() < end:
            s = self.status()
            if pred(s):
                return s
            time.sleep(0.1)
        return None

    def state(self):
        try:
            with open(os.path.join(self.d, "state.json")) as f:
                return json.load(f)
        except (OSError, json.JSONDecodeError):
            return {}

    def raw(self, data, timeout=5):
        s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        s.settimeout(timeout)
        s.connect(self.sock)
        s.sendall(data)
        reply = b""
        try:
            while not reply.endswith(b"\n"):
                chunk = s.recv(4096)
                if not chunk:
                    break
                reply += chunk
        except socket.timeout:
            pass
        s.close()
        return reply.decode(errors="replace")

    def stop(self, sig=signal.SIGTERM, timeout=180):
        if self.p.poll() is None:
            self.p.send_signal(sig)
        try:
            return self.p.wait(timeout)
        except subprocess.TimeoutExpired:
            self.p.kill()
            return self.p.wait()
        finally:
            self.drain()
            self.notify.close()


def event_lines(d):
    lines = []
    for name in sorted(os.listdir(d)):
        if name.startswith("events-") and name.endswith(".jsonl"):
            lines += open(os.path.join(d, name)).read().splitlines()
    return lines


def picks_per_operation(d, skip=0):
    """(cycle, operation) -> picks, over the event log's lines after the first `skip`."""
    counts = {}
    for line in event_lines(d)[skip:]:
        e = json.loads(line)
        if e.get("kind") == "pick":
            key = (e["cycle"], e["operation"])
            counts[key] = counts.get(key, 0) + 1
    return counts


root = tempfile.mkdtemp(prefix="parapick-serve-test-")
try:
    # 1. systemd's side: READY only once serving, STATUS, a watchdog fed by a health check.
    d = os.path.join(root, "basic"); os.makedirs(d)
    s = Serve(d)
    check("READY=1", s.wait_message("READY=1"), str(s.messages[:3]))
    check("STATUS with READY", any("STATUS=ready" in m for m in s.messages))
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

    # stop and abort: the job ends early, nothing is left held.
    for word in ("stop", "abort"):
        s.ctl("start", "3")
        s.wait_status(lambda x: x.get("progress", {}).get("phase") in ("started", "holding"), 300)
        rc, st, _ = s.ctl(word)
        check(f"ctl {word}", rc == 0 and st["state"] == "stopping", str(st))
        st = s.wait_status(lambda x: x.get("state") == "ready", 300)
        check(f"{word}: ended early", st is not None and "stopped" in st.get("detail", "") and st["progress"]["succeeded"] < 9, str(st))
        check(f"{word}: nothing held", s.state().get("phase") in ("placed", "started", "done"), str(s.state()))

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
    logged = len(event_lines(d))
    s.messages.clear()
    s.ctl("start", "3")
    s.wait_status(lambda x: x.get("progress", {}).get("phase") == "holding", 300)
    open(mine, "w").write(two)
    s.p.send_signal(signal.SIGHUP)
    st = s.wait_status(lambda x: x.get("state") == "ready", 600)
    check("SIGHUP mid-job: reloaded during the job", st is not None and any("STATUS=reloaded" in m for m in s.messages)
          and st.get("detail") == "job done", str(st))
    picks = picks_per_operation(d, logged)
    check("SIGHUP mid-job: cycle 0 ran the old job, cycles 1 and 2 the new one",
          st is not None and st["progress"]["succeeded"] == 3 + 2 + 2 and (0, 2) in picks and (1, 2) not in picks
          and (2, 1) in picks, f"{st} {sorted(picks)}")
    shutil.copy(JOB, mine)
    s.p.send_signal(signal.SIGHUP)
    check("reloaded back", s.wait_message("STATUS=reloaded"))

    # 6. SIGTERM in the middle of a job: the operation under way finishes, exit 0, nothing held.
    s.ctl("start", "5")
    s.wait_status(lambda x: x.get("progress", {}).get("phase") == "holding", 300)
    rc = s.stop(signal.SIGTERM)
    check("SIGTERM: exit 0", rc == 0, str(rc))
    check("STOPPING=1", any("STOPPING=1" in m for m in s.messages))
    st = s.state()
    check("SIGTERM: state consistent, nothing held", st.get("phase") in ("placed", "done"), str(st))
    check("SIGTERM: socket removed", not os.path.exists(s.sock))

    # 7. SIGKILL while an operation looks for its part (the two before it placed), restart:
    # resumes at that operation, and no part is picked twice.
    d = os.path.join(root, "kill"); os.makedirs(d)
    s = Serve(d)
    s.wait_message("READY=1")
    s.ctl("start", "2")
    end = time.time() + 300
    while time.time() < end:
        now = s.state()  # one read: the keys of one moment
        if now.get("phase") == "started" and now.get("operation") == 2:
            break
        s.drain()
        time.sleep(0.002)
    s.stop(signal.SIGKILL)
    before = s.state()
    check("killed before the third pick", before.get("phase") == "started" and before.get("operation") == 2, str(before))
    s = Serve(d)
    check("restart: READY", s.wait_message("READY=1"))
    st = s.wait_status(lambda x: x.get("state") == "ready" and x.get("detail") == "job done", 300)
    check("restart: the job resumed and finished", st is not None, str(s.status()))
    picks = picks_per_operation(d)
    check("every operation picked exactly once", sorted(picks) == [(c, o) for c in range(2) for o in range(3)] and set(picks.values()) == {1},
          str(picks))
    s.stop()

    # 8. SIGKILL with a part in the gripper: the restart refuses to move and asks; ack skip goes on.
    d = os.path.join(root, "holding"); os.makedirs(d)
    s = Serve(d)
    s.wait_message("READY=1")
    s.ctl("start")
    end = time.time() + 300
    while time.time() < end and s.state().get("phase") != "holding":
        s.drain()
        time.sleep(0.002)
    s.stop(signal.SIGKILL)
    held = s.state()  # what the restart will find
    check("killed while holding", held.get("phase") == "holding", str(held))
    s = Serve(d)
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
    check("the rest of the job ran", all(picks.get((0, o)) == 1 for o in range(held["operation"] + 1, 3)), str(picks))
    s.stop()
finally:
    shutil.rmtree(root, ignore_errors=True)

print(f"serve: {passed} passed, {failed} failed")
sys.exit(1 if failed else 0)
