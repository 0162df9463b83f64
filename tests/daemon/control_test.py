#!/usr/bin/python3
"""The control socket must never go deaf, and only one daemon may own a state directory or a
socket: a flood of idle sessions, descriptors exhausted, an idle session, a strict protocol, and a
second daemon. A real `parapick serve --dry-run` process; every wait and loop is bounded.
Usage: control_test.py PARAPICK SOURCE_DIR"""
import json, os, shutil, signal, socket, subprocess, sys, tempfile, time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import harness
from harness import check, read_line, Serve

PARAPICK, SRC = sys.argv[1], sys.argv[2]
harness.setup(PARAPICK, SRC)
root = tempfile.mkdtemp(prefix="parapick-control-test-")
serves = []


try:
    d = os.path.join(root, "flood"); os.makedirs(d)
    s = Serve(d, extra=["--session-idle-s", "1.5"], nofile=64); serves.append(s)
    check("READY", s.wait_message("READY=1"), s.stderr_text()[-1500:])

    # 1. More sessions than the cap: the one over it is told so and closed; the rest still work.
    held = [s.connect() for _ in range(16)]
    time.sleep(0.3)
    extra = s.connect()
    extra.sendall(b'{"cmd":"status"}\n')
    reply = read_line(extra)
    check("the 17th session is refused with a reason", '"ok":false' in reply and "too many control sessions" in reply, reply)
    extra.close()
    # ... but an operator's abort still gets through, over the cap.
    extra = s.connect()
    extra.sendall(b'{"cmd":"abort"}\n')
    reply = read_line(extra)
    check("an abort over the cap is taken", '"ok":true' in reply and '"latched":true' in reply, reply)
    extra.close()
    held[0].sendall(b'{"cmd":"reset"}\n')
    check("a session under the cap still answers", '"ok":true' in read_line(held[0]))
    for c in held:
        c.close()

    # 2. Descriptors exhausted (the daemon runs with a limit of 64): 80 connections at once, then
    #    all closed; the socket must answer again.
    flood = []
    for _ in range(80):
        try:
            flood.append(s.connect(timeout=1))
        except OSError:
            break
    time.sleep(0.5)
    for c in flood:
        c.close()
    ok = False
    end = time.time() + 10
    while time.time() < end and not ok:
        try:
            ok = '"ok":true' in s.raw(b'{"cmd":"status"}\n', timeout=1)
        except OSError:
            pass
        time.sleep(0.1)
    check(f"status answers after a flood of {len(flood)} connections under a 64-descriptor limit", ok)
    check("the daemon is still up", s.p.poll() is None)

    # 3. An idle session is closed after the idle timeout (1.5 s here).
    c = s.connect(timeout=5)
    t = time.time()
    data = c.recv(100)  # b"" when the daemon closes it
    check("an idle session is closed", data == b"" and 1.0 < time.time() - t < 4.5, f"{data!r} after {time.time() - t:.1f} s")
    c.close()

    # 4. The protocol is strict JSON: no YAML, no hex, no repeated or unknown keys.
    for bad, why in [(b"cmd: status\n", "not JSON"), (b'{"cmd":"start","cycles":0x10}\n', "not JSON"),
                     (b'{"cmd":"status","cmd":"abort"}\n', "given twice"), (b'{"cmd":"status","force":true}\n', "takes no key"),
                     (b'{"cmd":"start","cycles":2.5}\n', "not allowed"), (b'{"cmd":"start","cycles":"3"}\n', "whole number"),
                     (b"{'cmd':'status'}\n", "not JSON")]:
        reply = s.raw(bad)
        check(f"refused: {bad!r}", '"ok":false' in reply and why in reply, reply)
    st = s.status()
    check("nothing was started by any of them", st.get("state") == "ready", str(st))

    # 5. A second daemon on the same state directory (another socket) refuses to start, naming the first.
    r = subprocess.run([PARAPICK, "serve", "--cell", harness.CELL, "--dry-run", "--socket", os.path.join(root, "other.sock"),
                        "--state-dir", d, "--log-dir", d], capture_output=True, text=True, timeout=60)
    check("a second daemon on the same state directory: exit 2", r.returncode == 2, r.stderr[-500:])
    check("...naming the first", f"pid {s.p.pid}" in r.stderr, r.stderr[-500:])
    # ... and on the same socket (another state directory): the first one's socket stays.
    other = os.path.join(root, "other"); os.makedirs(other)
    r = subprocess.run([PARAPICK, "serve", "--cell", harness.CELL, "--dry-run", "--socket", s.sock, "--state-dir", other,
                        "--log-dir", other], capture_output=True, text=True, timeout=60)
    check("a second daemon on the same socket: exit 2", r.returncode == 2 and f"pid {s.p.pid}" in r.stderr, r.stderr[-500:])
    check("the first daemon's socket still answers", '"ok":true' in s.raw(b'{"cmd":"status"}\n'))
    check("SIGTERM: exit 0", s.stop() == 0)
finally:
    for s in serves:
        if s.p.poll() is None:
            s.p.kill()
            s.p.wait()
    shutil.rmtree(root, ignore_errors=True)

sys.exit(harness.finish("control"))
