#!/usr/bin/python3
"""parapick serve's footprint: CPU and resident memory while idle (a job paused), and resident
memory over a long dry run. Prints figures; asserts nothing.
Usage: daemon_bench.py PARAPICK SOURCE_DIR [CYCLES [PARAPICK_FAKE_HIWIN]]
With PARAPICK_FAKE_HIWIN, also the idle daemon without the simulation."""
import json, os, shutil, subprocess, sys, tempfile, time

PARAPICK, SRC = sys.argv[1], sys.argv[2]
CYCLES = int(sys.argv[3]) if len(sys.argv) > 3 else 100
d = tempfile.mkdtemp(prefix="parapick-daemon-bench-")
sock = os.path.join(d, "ctl.sock")
p = subprocess.Popen([PARAPICK, "serve", "--cell", f"{SRC}/config/cell.yaml", "--job", f"{SRC}/config/jobs/demo.yaml", "--dry-run",
                      "--socket", sock, "--state-dir", d, "--log-dir", d], stderr=subprocess.DEVNULL)


def ctl(*w):
    r = subprocess.run([PARAPICK, "ctl", "--socket", sock, *w], capture_output=True, text=True)
    return json.loads(r.stdout) if r.stdout.strip() else {}


def rss_mb():
    for line in open(f"/proc/{p.pid}/status"):
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    return 0


def cpu_s():
    f = open(f"/proc/{p.pid}/stat").read().rsplit(")", 1)[1].split()
    return (int(f[11]) + int(f[12])) / os.sysconf("SC_CLK_TCK")


try:
    for _ in range(200):
        if os.path.exists(sock) and ctl("status").get("ok"):
            break
        time.sleep(0.05)
    ctl("start", str(CYCLES))
    time.sleep(2)
    ctl("pause")
    while ctl("status").get("state") != "paused":
        time.sleep(0.1)
    while ctl("status").get("progress", {}).get("phase") not in ("placed", "idle", "started"):
        time.sleep(0.1)
    time.sleep(1)
    c0, t0 = cpu_s(), time.time()
    time.sleep(10)
    idle_cpu = (cpu_s() - c0) / (time.time() - t0) * 100
    print(f"idle (job paused), 10 s: {idle_cpu:.2f} % of one core, {rss_mb():.1f} MB resident")
    ctl("resume")
    samples = []
    t_start = time.time()
    while True:
        st = ctl("status")
        prog = st.get("progress", {})
        done = prog.get("succeeded", 0) + prog.get("failed", 0)
        samples.append((done, rss_mb()))
        if st.get("state") == "ready":
            break
        time.sleep(2)
    took = time.time() - t_start
    # Resident memory swings by a frame's buffers within an operation, so growth compares the
    # median of the first tenth after warm-up with the median of the last tenth.
    ops = max(n for n, _ in samples) or 1
    median = lambda xs: sorted(xs)[len(xs) // 2] if xs else float("nan")
    early = [m for n, m in samples if 0.1 * ops <= n < 0.2 * ops]
    late = [m for n, m in samples if n >= 0.9 * ops]
    warm = [m for n, m in samples if n >= 0.1 * ops]
    print(f"{CYCLES} cycles x 3 operations in {took:.0f} s: {prog.get('succeeded')} succeeded, {prog.get('failed')} failed")
    print(f"resident memory: {samples[0][1]:.1f} MB at the start; after warm-up min {min(warm):.1f}, max {max(warm):.1f} MB; "
          f"median {median(early):.1f} MB at 10-20 % of the run, {median(late):.1f} MB in the last 10 %: "
          f"growth {100 * (median(late) - median(early)) / median(early):+.1f} %")
finally:
    p.terminate()
    p.wait(60)
    shutil.rmtree(d, ignore_errors=True)


def real_cell_idle(fake_hiwin):
    """The daemon as on the cell, without the simulation: the HIWIN driver talking Modbus to a fake
    controller on loopback, the camera replaying recorded frames. Idle (ready, no job running)."""
    d2 = tempfile.mkdtemp(prefix="parapick-daemon-bench-real-")
    frames = os.path.join(d2, "frames")
    os.makedirs(frames)
    subprocess.run([PARAPICK, "render", f"{SRC}/config/scenes/demo.yaml", "--out", os.path.join(frames, "0001.png")],
                   check=True, capture_output=True)
    cell = open(f"{SRC}/config/cell.fake-hiwin.yaml").read().replace("source: /dev/video0", f"source: images:{frames}")
    cell = cell.replace("port: 15020", "port: 15027")
    open(os.path.join(d2, "cell.yaml"), "w").write(cell)
    hiwin = subprocess.Popen([fake_hiwin, "--port", "15027", "--time-scale", "0"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    sock2 = os.path.join(d2, "ctl.sock")
    q = subprocess.Popen([PARAPICK, "serve", "--cell", os.path.join(d2, "cell.yaml"), "--job", f"{SRC}/config/jobs/demo.yaml",
                          "--socket", sock2, "--state-dir", d2, "--log-dir", d2], stderr=subprocess.DEVNULL)
    try:
        for _ in range(200):
            r = subprocess.run([PARAPICK, "ctl", "--socket", sock2, "status"], capture_output=True, text=True)
            if '"ok":true' in r.stdout:
                break
            time.sleep(0.05)
        print(f"real cell (HIWIN driver to a loopback controller, recorded camera), status: {r.stdout.strip()[:80]}")
        time.sleep(1)
        t = lambda: sum(int(x) for x in open(f"/proc/{q.pid}/stat").read().rsplit(")", 1)[1].split()[11:13]) / os.sysconf("SC_CLK_TCK")
        c0, t0 = t(), time.time()
        time.sleep(10)
        cpu = (t() - c0) / (time.time() - t0) * 100
        rss = [int(l.split()[1]) / 1024 for l in open(f"/proc/{q.pid}/status") if l.startswith(("VmRSS:", "RssAnon:", "RssFile:"))]
        print(f"real cell idle, 10 s: {cpu:.2f} % of one core, {rss[0]:.1f} MB resident ({rss[1]:.1f} MB anonymous, "
              f"{rss[2]:.1f} MB mapped libraries)")
    finally:
        q.terminate()
        q.wait(60)
        hiwin.terminate()
        hiwin.wait(10)
        shutil.rmtree(d2, ignore_errors=True)


if len(sys.argv) > 4:
    real_cell_idle(sys.argv[4])
