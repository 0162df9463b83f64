#!/usr/bin/python3
"""parapick serve's footprint: CPU and resident memory while idle (a job paused), and resident
memory over a long dry run. Prints figures; asserts nothing.
Usage: daemon_bench.py PARAPICK SOURCE_DIR [CYCLES]"""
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
    warm = [m for n, m in samples if n >= 30] or [m for _, m in samples]
    print(f"{CYCLES} cycles x 3 operations in {took:.0f} s: {prog.get('succeeded')} succeeded, {prog.get('failed')} failed")
    print(f"resident memory: {samples[0][1]:.1f} MB at the start, after warm-up (10 cycles) min {min(warm):.1f} max {max(warm):.1f} MB, "
          f"growth {100 * (max(warm) - min(warm)) / min(warm):.1f} %")
finally:
    p.terminate()
    p.wait(60)
    shutil.rmtree(d, ignore_errors=True)
