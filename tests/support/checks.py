"""The checks of the Python end-to-end tests: each one counted, each failure printed with what was
seen, and the closing line "SUITE: N passed, N failed" that the test runner reads."""
import threading

passed = failed = 0
_lock = threading.Lock()  # checks may come from several threads (safety_test.py's scenarios)


def check(name, ok, detail=""):
    global passed, failed
    with _lock:
        if ok:
            passed += 1
        else:
            failed += 1
            print(f"FAILED: {name} {detail}", flush=True)


def finish(suite):
    """Prints the closing line; returns the exit status."""
    print(f"{suite}: {passed} passed, {failed} failed")
    return 1 if failed else 0
