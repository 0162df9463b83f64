#!/usr/bin/python3
"""parapick review end to end: a dry-run job with injected failures (a part's marker removed, a
robot fault) writes its event log and snapshots; the review of that log must give the figures of
the run's own --summary-json; the HTML report is opened in headless Chromium, which must log no
console message, and its screenshot must show the plots; damaged logs are still reviewed.
Every wait is bounded. Usage: review_test.py PARAPICK SOURCE_DIR"""
import json, os, re, shutil, struct, subprocess, sys, tempfile, zlib

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
import checks
from checks import check

PARAPICK, SRC = sys.argv[1], sys.argv[2]


def run(*args, timeout=300):
    return subprocess.run([PARAPICK, *args], capture_output=True, text=True, timeout=timeout)


def percentile(v, q):  # the review's definition: linear between closest ranks
    v = sorted(v)
    x = q * (len(v) - 1)
    i = int(x)
    return v[i] + (x - i) * (v[i + 1] - v[i]) if i + 1 < len(v) else v[i]


def png_pixels(path):
    """(width, height, rows of RGB(A) bytes) of an 8-bit non-interlaced PNG, as Chromium writes."""
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    pos, idat, w = 8, b"", 0
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            w, h, depth, colour, _, _, interlace = struct.unpack(">IIBBBBB", body)
            assert depth == 8 and interlace == 0 and colour in (2, 6)
            bpp = 3 if colour == 2 else 4
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    raw, stride, rows, prev = zlib.decompress(idat), w * bpp, [], bytearray(w * bpp)
    for y in range(h):
        f, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b, c = prev[i], prev[i - bpp] if i >= bpp else 0
            if f == 1: line[i] = (line[i] + a) & 255
            elif f == 2: line[i] = (line[i] + b) & 255
            elif f == 3: line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(line)
        prev = line
    return w, h, bpp, rows


def count_colour(shot, rgb, tol=12):
    w, h, bpp, rows = shot
    n = 0
    for line in rows:
        for x in range(0, w * bpp, bpp):
            if abs(line[x] - rgb[0]) <= tol and abs(line[x + 1] - rgb[1]) <= tol and abs(line[x + 2] - rgb[2]) <= tol:
                n += 1
    return n


def chromium(html, png):
    r = subprocess.run(["chromium", "--headless=new", "--no-sandbox", "--disable-gpu", "--hide-scrollbars", "--enable-logging=stderr",
                        "--log-level=0", "--window-size=1400,2400", f"--screenshot={png}", f"file://{html}"],
                       capture_output=True, text=True, timeout=180)
    console = [l for l in r.stderr.splitlines() if ":CONSOLE" in l]
    return r.returncode, console


root = tempfile.mkdtemp(prefix="parapick-review-test-")
try:
    # 1. A dry run with a part's marker removed and a robot fault, logging to a directory.
    logs = f"{root}/logs"
    r = run("run", f"{SRC}/config/jobs/demo-faults.yaml", "--cell", f"{SRC}/config/cell.yaml", "--dry-run", "--log-dir", logs,
            "--summary-json", f"{root}/summary.json")
    check("the run with failures ends with exit 1", r.returncode == 1, r.stderr[-500:])
    summary = json.load(open(f"{root}/summary.json"))
    totals = summary["totals"]
    check("both failures were injected", set(totals["failures_by_reason"]) == {"marker_not_found", "robot_fault"}, str(totals))

    # 2. The review gives the run's own figures.
    r = run("review", logs, "--json")
    check("review --json: exit 0", r.returncode == 0, r.stderr)
    rv = json.loads(r.stdout)
    for key in ("operations", "succeeded", "failed", "failures_by_reason"):
        check(f"review {key} = summary's", rv[key] == totals[key], f"{rv[key]} vs {totals[key]}")
    durations = [o["duration_s"] for o in summary["operations"]]
    for name, want in (("p50", percentile(durations, 0.5)), ("p95", percentile(durations, 0.95)), ("max", max(durations))):
        check(f"cycle_time_s.{name} = summary's", abs(rv["cycle_time_s"][name] - want) < 1e-6, f"{rv['cycle_time_s'][name]} vs {want}")
    check("moves per alignment = summary's", abs(rv["moves_per_alignment"]["mean"] - totals["moves_per_alignment_mean"]) < 1e-9,
          f"{rv['moves_per_alignment']} vs {totals['moves_per_alignment_mean']}")
    check("a snapshot per failure, each with its image", len(rv["snapshots"]) == totals["failed"]
          and all(s["image"] and os.path.getsize(s["image"]) > 1000 for s in rv["snapshots"]), str(rv["snapshots"]))
    check("nothing skipped in a clean log", rv["problems"]["bad_lines"] == 0 and rv["problems"]["unknown_schema"] == 0, str(rv["problems"]))
    r = run("review", logs)
    check("terminal summary", r.returncode == 0 and f"operations  {totals['operations']}: {totals['succeeded']} succeeded" in r.stdout
          and "robot_fault" in r.stdout and "cycle time  p50" in r.stdout, r.stdout)

    # 3. The HTML report: self-contained, rendered by Chromium without a console message, plots shown.
    html = f"{root}/report.html"
    r = run("review", logs, "--html", html)
    check("review --html: exit 0", r.returncode == 0, r.stderr)
    page = open(html).read()
    check("no scripts, nothing fetched", "<script" not in page and not re.search(r'(src|href)="(https?:)?//', page))
    check("five kinds of plot as SVG", page.count("<svg") >= 10 and "Cycle time" in page and "Robot moves per alignment" in page
          and "Final image error" in page and "Convergence of e6" in page and "Coarse correction" in page)
    check("the snapshots are inline", page.count("data:image/jpeg;base64,") == totals["failed"])
    rc, console = chromium(html, f"{root}/report.png")
    check("Chromium renders the report", rc == 0 and os.path.exists(f"{root}/report.png"), str(rc))
    check("no console messages", console == [], "\n".join(console))
    shot = png_pixels(f"{root}/report.png")
    bars, moves, dots = count_colour(shot, (31, 119, 180)), count_colour(shot, (44, 160, 44)), count_colour(shot, (214, 39, 40))
    check("the screenshot shows the cycle-time bars, the moves chart and the curves", bars > 200 and moves > 200 and dots > 20,
          f"blue {bars}, green {moves}, red {dots}")
    # The console check itself can fail: a page with a broken script is caught.
    open(f"{root}/broken.html", "w").write("<html><body><script>nosuchfunction();</script></body></html>")
    rc, console = chromium(f"{root}/broken.html", f"{root}/broken.png")
    check("a console error is caught (control)", any("nosuchfunction" in l for l in console), str(console))
    blank = png_pixels(f"{root}/broken.png")
    check("a page without plots has no plot colours (control)", count_colour(blank, (31, 119, 180)) == 0)

    # 4. Damaged logs: garbled and truncated lines, another schema, a missing snapshot image.
    bad = f"{root}/damaged"
    shutil.copytree(logs, bad)
    log = [f for f in os.listdir(bad) if f.startswith("events-")][0]
    with open(f"{bad}/{log}", "a") as f:
        f.write('{"schema":"parapick.events/1","kind":"operation_end","outco\n')
        f.write("\x00\x01 not json at all\n")
        f.write('{"schema":"parapick.events/7","kind":"operation_end","outcome":"ok"}\n')
    snaps = sorted(os.listdir(f"{bad}/snapshots"))
    os.remove(f"{bad}/snapshots/{[s for s in snaps if s.endswith('.jpg')][0]}")
    r = run("review", bad, "--json")
    d = json.loads(r.stdout) if r.returncode == 0 else {}
    check("damaged logs still reviewed", d.get("operations") == totals["operations"] and d.get("failed") == totals["failed"], r.stderr)
    check("damage counted", d.get("problems", {}).get("bad_lines") == 2 and d["problems"]["unknown_schema"] == 1
          and d["problems"]["missing_snapshot_files"] == 1, str(d.get("problems")))
    r = run("review", bad, "--html", f"{root}/damaged.html")
    check("damaged: report still written, the missing image shown as such", r.returncode == 0 and "image missing" in open(f"{root}/damaged.html").read())

    # 5. Time windows and bad arguments.
    r = run("review", logs, "--json", "--until", "2000-01-01")
    check("--until before everything: nothing", r.returncode == 0 and json.loads(r.stdout)["operations"] == 0, r.stdout[:200])
    r = run("review", logs, "--json", "--since", "2000-01-01", "--shift", "00:00-24:00")
    check("--since and a whole-day --shift: everything", r.returncode == 0 and json.loads(r.stdout)["operations"] == totals["operations"],
          r.stderr)
    r = run("review", logs, "--since", "last tuesday")
    check("bad --since: exit 2 naming it", r.returncode == 2 and "--since 'last tuesday'" in r.stderr, r.stderr)
    r = run("review", logs, "--shift", "6-14")
    check("bad --shift: exit 2", r.returncode == 2 and "HH:MM-HH:MM" in r.stderr, r.stderr)
    r = run("review", f"{root}/nowhere")
    check("missing directory: exit 2", r.returncode == 2 and "no such file" in r.stderr, r.stderr)
    os.makedirs(f"{root}/empty")
    r = run("review", f"{root}/empty")
    check("no log in the directory: exit 2", r.returncode == 2 and "no event log" in r.stderr, r.stderr)
finally:
    shutil.rmtree(root, ignore_errors=True)

sys.exit(checks.finish("review"))
