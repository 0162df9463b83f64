"""The checks of the Python end-to-end tests: each one counted, each failure printed with what was
seen, and the closing line "SUITE: N passed, N failed" that the test runner reads."""
import threading, time

passed = failed = 0
_lock = threading.Lock()  # checks may come from several threads (safety_test.py's scenarios)
# Where a passing run spent its time: the seconds from the previous check to each one. A slow CI
# run (serve_basic took 339 s there and 45 s here) said nothing of where until these were printed.
_start = _last = time.monotonic()
_steps = []


def check(name, ok, detail=""):
    global passed, failed
    global _last
    with _lock:
        now = time.monotonic()
        _steps.append((now - _last, name))
        _last = now
        if ok:
            passed += 1
        else:
            failed += 1
            print(f"FAILED: {name} {detail}", flush=True)


def finish(suite):
    """Prints the slowest steps and the closing line; returns the exit status."""
    slowest = sorted(_steps, reverse=True)[:5]
    print(f"{suite}: {time.monotonic() - _start:.1f} s in all; the slowest steps (seconds up to the check): "
          + "; ".join(f"{t:.1f} {name}" for t, name in slowest))
    print(f"{suite}: {passed} passed, {failed} failed")
    return 1 if failed else 0
