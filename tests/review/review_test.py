#!/usr/bin/python3
"""parapick review end to end: a dry-run job with injected failures (a part's marker removed, a
robot fault) writes its event log and snapshots; the review of that log must give the figures of
the run's own --summary-json; the HTML report is opened in headless Chromium, which must log no
console message, and its screenshot must show the plots; the plots' ticks are round (1-2-5 steps)
and a night shift's time axis reads in clock times with the date where the day changes; damaged
logs are still reviewed. Across cells (--by-cell): dry runs of cells with different cell_name and an
old log without the cell key, a row each equal to that directory's own review, and the report
with the cells side by side, rendered and screenshotted. No Chromium is a failure, never a skip.
Every wait is bounded. Usage: review_test.py PARAPICK SOURCE_DIR"""
import datetime, json, math, os, re, shutil, socket, struct, subprocess, sys, tempfile, zlib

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


def chromium(html, png, size=(1400, 2400)):
    try:
        r = subprocess.run(["chromium", "--headless=new", "--no-sandbox", "--disable-gpu",
                            "--hide-scrollbars", "--enable-logging=stderr", "--log-level=0",
                            f"--window-size={size[0]},{size[1]}", f"--screenshot={png}",
                            f"file://{html}"],
                           capture_output=True, text=True, timeout=180)
    except FileNotFoundError:  # a failure, in CI and out of it: the report would go unchecked
        print("FAILED: no chromium on PATH (apt-get install -y chromium)", flush=True)
        sys.exit(1)
    console = [l for l in r.stderr.splitlines() if ":CONSOLE" in l]
    return r.returncode, console


def luminance_variance(shot):
    """Variance of the grey level over every 3rd pixel of every 3rd row: 0 for a blank page."""
    w, h, bpp, rows = shot
    v = [(line[x] * 299 + line[x + 1] * 587 + line[x + 2] * 114) / 1000
         for line in rows[::3] for x in range(0, w * bpp, 3 * bpp)]
    mean = sum(v) / len(v)
    return sum((x - mean) ** 2 for x in v) / len(v)


def plots(page):
    """Each SVG plot of the report: its title, tick labels by class (x, y numbers; t clock times;
    d dates), axis titles, the frame's right edge and the x of its legend's labels."""
    out = []
    for svg in re.findall(r'<svg class="plot".*?</svg>', page, re.S):
        labels = {}
        for cls, text in re.findall(r'class="tl (\w)"[^>]*>([^<]*)<', svg):
            labels.setdefault(cls, []).append(text)
        frame = r'<rect x="([\d.]+)" y="[\d.]+" width="([\d.]+)" height="[\d.]+" class="frame"'
        fx, fw = re.search(frame, svg).groups()
        legend = re.findall(r'<text x="([\d.]+)" y="[\d.]+" class="lg"', svg)
        out.append({"title": re.search(r'class="title">([^<]*)<', svg).group(1),
                    "labels": labels, "axis_titles": re.findall(r'class="al"[^>]*>([^<]*)<', svg),
                    "frame_right": float(fx) + float(fw), "legend_x": [float(x) for x in legend]})
    return out


def not_one_two_five(labels):
    """Why the labels are not evenly spaced whole multiples of 1, 2 or 5 times a power of ten,
    written with the decimals that step needs; empty when they are."""
    v = [float(x) for x in labels]
    if len(v) == 1:  # a single bar's tick
        return "" if v[0] == round(v[0]) else f"{labels}: one tick, not whole"
    if len(v) < 1 or v[1] <= v[0]:
        return f"{labels}: not ascending"
    step = v[1] - v[0]
    e = math.floor(math.log10(step) + 1e-9)
    if min(abs(step / 10 ** e - m) for m in (1, 2, 5)) > 1e-6:
        return f"{labels}: step {step:g} is not 1, 2 or 5 x 10^k"
    if (any(abs(b - a - step) > 1e-6 * step for a, b in zip(v, v[1:]))
            or any(abs(x / step - round(x / step)) > 1e-6 for x in v)):
        return f"{labels}: not even multiples of {step:g}"
    if any(len(x.partition(".")[2]) != max(0, -e) for x in labels):
        return f"{labels}: not {max(0, -e)} decimals"
    return ""


def check_round_ticks(prefix, charts):
    for c in charts:
        for axis in ("x", "y"):
            if c["labels"].get(axis):
                why = not_one_two_five(c["labels"][axis])
                check(f"{prefix}{c['title']}: {axis} ticks at a 1-2-5 step", why == "", why)


def not_clock(labels):
    """Why the labels are not HH:MM clock times a whole clock step apart; empty when they are."""
    if len(labels) < 2 or not all(re.fullmatch(r"([01]\d|2[0-3]):[0-5]\d", x) for x in labels):
        return f"{labels}: not HH:MM"
    minutes = [int(x[:2]) * 60 + int(x[3:]) for x in labels]
    steps = {(b - a) % 1440 for a, b in zip(minutes, minutes[1:])}
    if len(steps) != 1 or steps.pop() not in (0, 1, 2, 5, 10, 15, 30, 60, 120, 180, 360, 720):
        return f"{labels}: not one clock step apart"
    return ""


def night_shift(logs, night):
    """The dry run's events twelve times, half an hour apart from 21:00 UTC: past midnight."""
    os.makedirs(night)
    log = [f for f in os.listdir(logs) if f.startswith("events-")][0]
    events = [json.loads(l) for l in open(f"{logs}/{log}")]
    utc = lambda e: datetime.datetime.fromisoformat(e["time"].replace("Z", "+00:00"))
    start = datetime.datetime(2026, 12, 12, 21, 0, tzinfo=datetime.timezone.utc)
    with open(f"{night}/events-2026-12-12.jsonl", "w") as f:
        for k in range(12):
            for e in events:
                t = start + (utc(e) - utc(events[0])) + datetime.timedelta(minutes=30 * k)
                stamp = t.strftime("%Y-%m-%dT%H:%M:%S.") + f"{t.microsecond // 1000:03d}Z"
                f.write(json.dumps({**e, "time": stamp}) + "\n")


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
    events = [json.loads(l) for f in os.listdir(logs) if f.startswith("events-") for l in open(f"{logs}/{f}")]
    check("every event names its cell: by default the host name",
          events and all(e.get("cell") == socket.gethostname() for e in events),
          str({e.get("cell") for e in events}))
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
    # The plots read as a person reads them: round ticks, a legend beside the data, no 2.6e-04.
    charts = plots(page)
    check("ten plots with ticks", len(charts) == 10
          and all(c["labels"].get("y") for c in charts), str(len(charts)))
    check_round_ticks("", charts)
    coarse = [c for c in charts if c["title"].startswith("Coarse correction")][0]
    check("a dry run's seconds: time in seconds after the first event",
          coarse["axis_titles"][0].startswith("seconds after ") and coarse["labels"].get("x"),
          str(coarse))
    check("the coarse chart's legend is right of its frame",
          coarse["legend_x"] and min(coarse["legend_x"]) > coarse["frame_right"], str(coarse))
    traces, entries = len(re.findall(r"<polyline", page)) // 6, page.count('class="swatch"')
    beside = (r'<div class="beside"><div class="plots">(<svg class="plot".*?</svg>){6}</div>'
              r'<div class="legend">')
    check("one legend beside the convergence plots, an entry per trace",
          traces >= 1 and entries == traces and re.search(beside, page, re.S),
          f"{traces} traces, {entries} entries")

    # A night shift: the time axis in clock times, the date where the day changes.
    night_shift(logs, f"{root}/night")
    r = subprocess.run([PARAPICK, "review", f"{root}/night", "--html", f"{root}/night.html"],
                       capture_output=True, text=True, timeout=300,
                       env={**os.environ, "TZ": "UTC0"})
    check("review of the night shift: exit 0", r.returncode == 0, r.stderr)
    night_page = open(f"{root}/night.html").read()
    coarse = [c for c in plots(night_page) if c["title"].startswith("Coarse correction")][0]
    why = not_clock(coarse["labels"].get("t", []))
    check("the night shift's time axis: HH:MM a clock step apart",
          why == "" and "x" not in coarse["labels"], why or str(coarse))
    clock = coarse["labels"].get("t", [""])
    check("from 21:00 to past 02:30 in UTC", clock[0] == "21:00" and clock[-1] == "03:00",
          str(clock))
    check("the date under the first tick and where the day changes",
          coarse["labels"].get("d") == ["2026-12-12", "2026-12-13"]
          and coarse["axis_titles"][0] == "local time", str(coarse))
    check_round_ticks("night, ", plots(night_page))
    rc, console = chromium(f"{root}/night.html", f"{root}/night.png", size=(1000, 800))
    check("Chromium renders the night report",
          rc == 0 and os.path.exists(f"{root}/night.png") and console == [], f"{rc} {console}")
    night_shot = png_pixels(f"{root}/night.png")
    check("the screenshot is a PNG of the window's size", night_shot[:2] == (1000, 800),
          str(night_shot[:2]))
    variance = luminance_variance(night_shot)
    check("the screenshot is not blank", variance > 200, f"grey-level variance {variance:.1f}")

    # The console check itself can fail: a page with a broken script is caught.
    open(f"{root}/broken.html", "w").write("<html><body><script>nosuchfunction();</script></body></html>")
    rc, console = chromium(f"{root}/broken.html", f"{root}/broken.png")
    check("a console error is caught (control)", any("nosuchfunction" in l for l in console), str(console))
    blank = png_pixels(f"{root}/broken.png")
    check("a page without plots has no plot colours (control)", count_colour(blank, (31, 119, 180)) == 0)
    blank_variance = luminance_variance(blank)
    check("a blank page's screenshot fails the blank test (control)", blank_variance < 1,
          str(blank_variance))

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

    # 6. Across cells: two cells that name themselves in their cell files, and an old log whose
    # events name no cell (named after its directory).
    cells = f"{root}/cells"
    base_cell = open(f"{SRC}/config/cell.yaml").read()
    # cell-a runs the old log's job with another seed: with the same one its figures would be the
    # old log's to the digit, and its lines would lie under old-cell's in every plot.
    for name, job, seed in (("cell-a", "demo-faults.yaml", "7"), ("cell-b", "demo.yaml", None)):
        open(f"{root}/{name}.yaml", "w").write(base_cell + f"\ncell_name: {name}\n")
        r = run("run", f"{SRC}/config/jobs/{job}", "--cell", f"{root}/{name}.yaml", "--dry-run",
                "--log-dir", f"{cells}/{name}-logs", *(("--seed", seed) if seed else ()))
        check(f"{name}: the dry run ran", r.returncode in (0, 1) and "Traceback" not in r.stderr, r.stderr[-300:])
        lines = [json.loads(l) for f in os.listdir(f"{cells}/{name}-logs") if f.startswith("events-")
                 for l in open(f"{cells}/{name}-logs/{f}")]
        check(f"{name}: every event names it", lines and all(e.get("cell") == name for e in lines),
              str({e.get("cell") for e in lines}))
    old = f"{cells}/old-cell"
    shutil.copytree(logs, old)
    for dirpath, _, files in os.walk(old):
        for f in files:
            if f.endswith(".jsonl"):
                stripped = [json.dumps({k: v for k, v in json.loads(l).items() if k != "cell"})
                            for l in open(f"{dirpath}/{f}")]
                open(f"{dirpath}/{f}", "w").write("\n".join(stripped) + "\n")
    check("the old log names no cell", '"cell"' not in open(f"{old}/{[f for f in os.listdir(old) if f.startswith('events-')][0]}").read())
    dirs = [f"{cells}/cell-a-logs", f"{cells}/cell-b-logs", old]
    names = ["cell-a", "cell-b", "old-cell"]
    r = run("review", *dirs, "--by-cell", "--json")
    check("review --by-cell --json: exit 0", r.returncode == 0, r.stderr)
    by = json.loads(r.stdout) if r.returncode == 0 else {"cells": []}
    check("exactly {\"cells\": [...]}, a row per cell in name order", list(by) == ["cells"]
          and [c["cell"] for c in by["cells"]] == names, r.stdout[:300])
    for d, c in zip(dirs, by["cells"]):
        own = json.loads(run("review", d, "--json").stdout)
        for key in ("operations", "succeeded", "failed", "success_rate", "failures_by_reason", "cycle_time_s",
                    "moves_per_alignment", "final_abs_errors", "coarse_correction_mm", "drift_warning", "from", "to", "jobs"):
            check(f"{c['cell']}: {key} = its own review's", c[key] == own[key], f"{c[key]} vs {own[key]}")
    check("cell-a's rehearsed failures are its own", by["cells"] and by["cells"][0]["failures_by_reason"]
          == {"marker_not_found": 1, "robot_fault": 1} and by["cells"][1]["failures_by_reason"] == {}, str(by["cells"][:2]))
    r = run("review", *dirs, "--by-cell")
    rows = {l.split()[0]: l for l in r.stdout.splitlines()[2:5]} if r.returncode == 0 else {}
    check("review --by-cell: a row per cell with operations and succeeded",
          all(n in rows and rows[n].split()[1:3] == [str(c["operations"]), str(c["succeeded"])]
              for n, c in zip(names, by["cells"])), r.stdout + r.stderr)
    merged = json.loads(run("review", *dirs, "--json").stdout)
    check("without --by-cell the directories are reviewed as one, as before",
          merged["operations"] == sum(c["operations"] for c in by["cells"]), str(merged["operations"]))

    html = f"{root}/cells.html"
    r = run("review", *dirs, "--by-cell", "--html", html)
    check("review --by-cell --html: exit 0", r.returncode == 0 and f"report: {html}" in r.stdout, r.stderr)
    page = open(html).read() if r.returncode == 0 else ""
    check("no scripts, nothing fetched", "<script" not in page and not re.search(r'(src|href)="(https?:)?//', page))
    charts = plots(page)
    check("four plots across cells", [c["title"] for c in charts] == [
        "Cycle time by cell", "Robot moves per alignment by cell", "Coarse correction over time by cell",
        "Final image error (e1, e2) by cell"], str([c["title"] for c in charts]))
    for c in charts:
        svg = [x for x in re.findall(r'<svg class="plot".*?</svg>', page, re.S) if f'class="title">{c["title"]}<' in x][0]
        legend = re.findall(r'class="lg">([^<]*)<', svg)
        check(f"{c['title']}: the legend names each cell, right of the frame", legend == names
              and min(c["legend_x"]) > c["frame_right"], f"{legend} {c['legend_x']} {c['frame_right']}")
        lines = len(re.findall(r"<polyline", svg))
        check(f"{c['title']}: a line per cell (dots for the scatter)", lines == (0 if "error" in c["title"] else 3), str(lines))
    check_round_ticks("cells, ", charts)
    rc, console = chromium(html, f"{root}/cells.png", size=(1400, 1200))
    check("Chromium renders the report across cells", rc == 0 and os.path.exists(f"{root}/cells.png"), str(rc))
    check("no console messages (cells)", console == [], "\n".join(console))
    shot = png_pixels(f"{root}/cells.png") if rc == 0 else (1, 1, 3, [bytearray(3)])
    rgbs = ((31, 119, 180), (214, 39, 40), (44, 160, 44))
    colours = {n: count_colour(shot, rgb, tol=20) for n, rgb in zip(names, rgbs)}
    check("the screenshot is not blank (cells)", luminance_variance(shot) > 200)
    # Against a control: the same page with the lines and dots taken out (its legends and the
    # table's swatches keep their colour). Each cell's lines must add pixels of its colour beyond
    # that. A fixed count failed now and then: two cells with the same histogram (three operations
    # each, the same moves) draw one line over the other, so the first cell may show only in the
    # coarse-correction line and the scatter's dots (about 50 pixels); 25 is a line or dots seen.
    bare = re.sub(r'<circle cx="[\d.]+" cy="[\d.]+" r="2(\.5)?"[^>]*/>', "",
                  re.sub(r"<polyline .*?</polyline>", "", page))
    open(f"{root}/bare.html", "w").write(bare)
    rc, _ = chromium(f"{root}/bare.html", f"{root}/bare.png", size=(1400, 1200))
    bare_shot = png_pixels(f"{root}/bare.png") if rc == 0 else shot
    bare_colours = {n: count_colour(bare_shot, rgb, tol=20) for n, rgb in zip(names, rgbs)}
    added = {n: colours[n] - bare_colours[n] for n in names}
    check("the screenshot shows each cell's lines in its colour (pixels beyond the page without lines)",
          rc == 0 and all(v >= 25 for v in added.values()), f"with lines {colours}, without {bare_colours}")

    # Bad directories name themselves.
    r = run("review", dirs[0], f"{root}/nowhere", "--by-cell")
    check("--by-cell, a missing directory: exit 2 naming it", r.returncode == 2 and f"{root}/nowhere" in r.stderr, r.stderr)
    r = run("review", dirs[0], f"{root}/empty", "--by-cell")
    check("--by-cell, a directory without a log: exit 2 naming it",
          r.returncode == 2 and f"{root}/empty: no event log" in r.stderr, r.stderr)
finally:
    if not os.environ.get("PARAPICK_KEEP"): shutil.rmtree(root, ignore_errors=True)

sys.exit(checks.finish("review"))
