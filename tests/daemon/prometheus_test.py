#!/usr/bin/python3
"""parapick serve's metrics read by a real Prometheus (Debian's `prometheus`, 2.42): the server runs
on loopback with a generated scrape configuration (every second) pointing at `parapick serve
--dry-run` with `metrics: {listen: 127.0.0.1:PORT}`; the demo job runs; after two scrapes past the
job's end, Prometheus' HTTP API must give the operation counts, the moves-per-alignment histogram
and the mode exactly as the run's own record has them (the event log, ctl status, state.json).
If Prometheus cannot start the test fails under CI=true, and elsewhere exits 77 (ctest: skipped,
with the reason printed). Every wait is bounded.
Usage: prometheus_test.py PARAPICK SOURCE_DIR"""
import json, os, shutil, socket, subprocess, sys, tempfile, time, urllib.parse, urllib.request
from collections import Counter

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import harness
from harness import check, Serve, event_lines

PARAPICK, SRC = sys.argv[1], sys.argv[2]
PROMETHEUS = os.environ.get("PROMETHEUS", "/usr/bin/prometheus")
CI = os.environ.get("CI") == "true"
harness.setup(PARAPICK, SRC)


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def get(url, timeout=2):
    with urllib.request.urlopen(url, timeout=timeout) as r:
        return r.read().decode()


def query(base, q):
    """The result vector of an instant query: [(labels, value)]."""
    reply = json.loads(get(f"{base}/api/v1/query?" + urllib.parse.urlencode({"query": q})))
    if reply.get("status") != "success":
        raise RuntimeError(f"{q}: {reply}")
    return [(r["metric"], float(r["value"][1])) for r in reply["data"]["result"]]


def wait_for(pred, timeout):
    end = time.time() + timeout
    while time.time() < end:
        try:
            got = pred()
            if got:
                return got
        except (OSError, ValueError, RuntimeError):
            pass
        time.sleep(0.2)
    return None


root = tempfile.mkdtemp(prefix="parapick-prometheus-test-")
prom = serve = None
try:
    metrics_port, web_port = free_port(), free_port()
    cell = os.path.join(root, "cell.yaml")
    with open(harness.CELL) as f, open(cell, "w") as out:
        out.write(f.read() + f'\nmetrics: {{listen: "127.0.0.1:{metrics_port}"}}\n')
    config = os.path.join(root, "prometheus.yml")
    with open(config, "w") as f:
        f.write(f"""global: {{scrape_interval: 1s, scrape_timeout: 1s, evaluation_interval: 1s}}
scrape_configs:
  - job_name: parapick
    static_configs:
      - targets: ["127.0.0.1:{metrics_port}"]
        labels: {{cell: "test-cell"}}
""")

    # Prometheus first: it must be there to see the job. Its own storage, loopback only.
    base = f"http://127.0.0.1:{web_port}"
    prom_log = open(os.path.join(root, "prometheus.log"), "w")
    try:
        prom = subprocess.Popen([PROMETHEUS, f"--config.file={config}", f"--storage.tsdb.path={root}/tsdb",
                                 f"--web.listen-address=127.0.0.1:{web_port}", "--log.level=warn"],
                                stdout=prom_log, stderr=prom_log)
        ready = wait_for(lambda: prom.poll() is None and "Ready" in get(f"{base}/-/ready"), 30)
    except OSError as e:
        ready, prom = None, None
        print(f"prometheus: {e}")
    if not ready:
        log = open(os.path.join(root, "prometheus.log")).read()[-2000:]
        why = f"Prometheus ({PROMETHEUS}) did not start on 127.0.0.1:{web_port}: {log}"
        if not CI:
            print(f"SKIPPED: {why} (install it: scripts/install-deps.sh --test; under CI=true this fails)")
            sys.exit(77)
        check("prometheus starts", False, why)
        sys.exit(harness.finish("prometheus"))

    d = os.path.join(root, "serve")
    os.makedirs(d)
    serve = Serve(d, cell=cell)
    check("READY=1", serve.wait_message("READY=1", 60), serve.stderr_text()[-2000:])
    rc, st, _ = serve.ctl("start")
    check("ctl start", rc == 0 and st["state"] == "running", str(st))
    st = serve.wait_status(lambda x: x.get("state") == "ready" and x.get("progress", {}).get("phase") is None
                           or (x.get("state") == "ready" and "job done" in x.get("detail", "")), 120)
    check("job done", st is not None and "job done" in st.get("detail", ""), str(serve.status()))
    job_end = time.time()

    # Two scrapes after the end: timestamp(up) is the newest scrape's time; with one a second, a
    # scrape more than a second after the end is at least the second one after it.
    def scraped_twice():
        r = query(base, 'timestamp(up{job="parapick"})')
        up = query(base, 'up{job="parapick"}')
        return r and up and up[0][1] == 1 and r[0][1] > job_end + 1.05
    check("two scrapes after the job's end", wait_for(scraped_twice, 20) is not None,
          str(query(base, 'up{job="parapick"}')))

    # The run's own record: the event log's operation_end and aligned events.
    events = [json.loads(line) for line in event_lines(d)]
    ends = Counter((e["outcome"], e["part"], e["target"]) for e in events if e["kind"] == "operation_end")
    aligned = [e for e in events if e["kind"] == "aligned"]
    check("the job did its operations", sum(ends.values()) == 3, str(ends))

    ops = {(m["outcome"], m["part"], m["target"]): v for m, v in query(base, "parapick_operations_total")}
    check("operations by outcome, part and target = the event log", ops == dict(ends), f"{ops} against {dict(ends)}")
    ok = sum(v for (outcome, _, _), v in ops.items() if outcome == "ok")
    check("operations ok = ctl status' succeeded", ok == st["progress"]["succeeded"], f"{ok} {st.get('progress')}")
    check("the cell label from the scrape configuration",
          all(m.get("cell") == "test-cell" for m, _ in query(base, "parapick_operations_total")))

    for phase in ("pick", "place"):
        mine = [e["moves"] for e in aligned if e.get("phase") == phase]
        count = query(base, f'parapick_moves_per_alignment_count{{phase="{phase}"}}')
        total = query(base, f'parapick_moves_per_alignment_sum{{phase="{phase}"}}')
        check(f"moves per alignment ({phase}): count = the aligned events",
              count and count[0][1] == len(mine), f"{count} against {len(mine)}")
        check(f"moves per alignment ({phase}): sum = their moves",
              total and total[0][1] == sum(mine), f"{total} against {sum(mine)}")
        inf = query(base, f'parapick_moves_per_alignment_bucket{{phase="{phase}",le="+Inf"}}')
        check(f"moves per alignment ({phase}): +Inf bucket = count", inf and inf[0][1] == len(mine), str(inf))
    aligns = {m["phase"]: v for m, v in query(base, "parapick_alignments_total")}
    check("alignments = the aligned events", aligns == dict(Counter(e["phase"] for e in aligned)), str(aligns))

    modes = {m["mode"]: v for m, v in query(base, "parapick_mode")}
    state = serve.status().get("state")
    check("the mode: one series per mode, 1 for ctl status' state",
          modes.get(state) == 1 and sum(modes.values()) == 1 and len(modes) == 7, f"{modes} {state}")
    check("state.json agrees: done", serve.state().get("phase") == "done", str(serve.state()))
    check("control requests counted", any(m["command"] == "start" and v >= 1
                                          for m, v in query(base, "parapick_control_requests_total")))
    # Series announced from the start: what has not happened is 0, not absent (an alert on a rate
    # of faults or aborts works before the first one).
    faults = {m["kind"]: v for m, v in query(base, "parapick_robot_faults_total")}
    check("fault kinds at 0 before any fault",
          faults == {k: 0 for k in ("fault", "timeout", "link_lost", "not_supported", "stopped")}, str(faults))
    requests = {m["command"]: v for m, v in query(base, "parapick_control_requests_total")}
    check("every control command has a series; abort 0", len(requests) == 9 and requests.get("abort") == 0,
          str(requests))
    detections = {m["result"]: v for m, v in query(base, "parapick_detections_total")}
    check("detection results announced", {"found", "marker_not_found", "ambiguous", "marker_left_image"}
          <= set(detections) and detections["found"] > 0, str(detections))
    check("robot moves counted", (query(base, "parapick_robot_moves_total") or [({}, 0)])[0][1] > 0)
    check("robot link up (in-process robot)", (query(base, "parapick_robot_link_up") or [({}, 0)])[0][1] == 1)
    info = query(base, "parapick_build_info")
    check("build info", len(info) == 1 and info[0][0].get("strategy") in ("paper", "fast")
          and info[0][0].get("version"), str(info))
    # A second daemon (its own state directory and socket) with the same address cannot bind it:
    # it does not start (exit 2), and says which address and why.
    d2 = os.path.join(root, "second")
    os.makedirs(d2)
    second = Serve(d2, cell=cell)
    try:
        rc2 = second.p.wait(60)
    except subprocess.TimeoutExpired:
        rc2 = None
    second.stop()
    err2 = second.stderr_text()
    check("a second daemon on the same metrics address exits 2, naming it",
          rc2 == 2 and f"cannot listen on 127.0.0.1:{metrics_port}" in err2, f"{rc2} {err2[-500:]}")
    check("daemon stops with 0", serve.stop() == 0)
    serve = None
finally:
    if serve:
        serve.stop()
    if prom:
        prom.terminate()
        try:
            prom.wait(10)
        except subprocess.TimeoutExpired:
            prom.kill()
            prom.wait()
    shutil.rmtree(root, ignore_errors=True)
sys.exit(harness.finish("prometheus"))
