"""The harness of the daemon tests: plays systemd's side (a NOTIFY_SOCKET datagram socket) and an
operator's (parapick ctl, and raw bytes on the control socket) around one `parapick serve`
process, and a fake HIWIN controller process whose command log says what reached the wire.
Every wait is bounded."""
import json, os, signal, socket, subprocess, sys, threading, time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from checks import check, finish  # noqa: F401 (the tests take them from here)

PARAPICK = None  # set by the test: the parapick binary
CELL = JOB = CONFIG = None

# The daemon's tests are about what it does, not how precisely it aligns: one frame a stop instead
# of the shipped cells' average over three, which would make every job three times longer to
# render (under ThreadSanitizer most of all) and change nothing they check.
ONE_FRAME = ("frames_per_look: 3 ", "frames_per_look: 1 ")


def behaviour_copy(src, dest_dir, replace=()):
    """The cell file `src` with one frame a stop and each (old, new) of `replace` done, in `dest_dir`."""
    text = open(src).read()
    for old, new in (ONE_FRAME, *replace):
        if old not in text:
            raise RuntimeError(f"{src} has no '{old}' to replace")
        text = text.replace(old, new, 1)
    path = os.path.join(dest_dir, f"{os.path.splitext(os.path.basename(src))[0]}-{time.monotonic_ns()}.yaml")
    with open(path, "w") as f:
        f.write(text)
    return path


def setup(parapick, src):
    global PARAPICK, CELL, JOB, CONFIG
    import atexit, shutil, tempfile
    CONFIG = f"{src}/config"
    cells = tempfile.mkdtemp(prefix="parapick-cells-")
    atexit.register(shutil.rmtree, cells, True)
    PARAPICK, CELL, JOB = parapick, behaviour_copy(f"{CONFIG}/cell.yaml", cells), f"{src}/config/jobs/demo.yaml"


class Serve:
    """One daemon with its own notify socket, control socket, state and log directory."""

    def __init__(self, d, job="default", watchdog_usec=300000, cell=None, extra=(), nofile=None, socket_path=None):
        job = JOB if job == "default" else job
        cell = cell or CELL
        self.d = d
        self.sock = socket_path or os.path.join(d, "ctl.sock")
        self.notify_path = os.path.join(d, f"notify-{time.monotonic_ns()}.sock")
        self.notify = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
        self.notify.bind(self.notify_path)
        self.notify.settimeout(0.2)
        self.messages = []
        # The daemon pings the watchdog every 150 ms; undrained, the socket's queue fills within a
        # minute or two (sooner under ThreadSanitizer, where a run is slower) and the daemon's later
        # datagrams, STATUS lines among them, are dropped. A reader keeps it empty.
        self.reader = threading.Thread(target=self._read_notify, daemon=True)
        self.reader.start()
        env = dict(os.environ, NOTIFY_SOCKET=self.notify_path, WATCHDOG_USEC=str(watchdog_usec))
        args = [PARAPICK, "serve", "--cell", cell, "--dry-run", "--socket", self.sock, "--state-dir", d, "--log-dir", d]
        if job:
            args += ["--job", job]
        args += list(extra)
        self.err = open(os.path.join(d, "serve.err"), "a")

        def limits():  # in the child: a descriptor limit, as `ulimit -n` would set
            if nofile:
                import resource
                resource.setrlimit(resource.RLIMIT_NOFILE, (nofile, nofile))

        # preexec_fn only when asked: it is not safe beside other threads (safety_test.py runs several).
        self.p = subprocess.Popen(args, env=env, stderr=self.err, stdout=subprocess.DEVNULL, preexec_fn=limits if nofile else None)

    def stderr_text(self):
        """What the daemon has written to its stderr (the journal on a real cell) so far."""
        with open(self.err.name) as f:
            return f.read()

    def _read_notify(self):
        while True:
            try:
                self.messages.append(self.notify.recv(4096).decode())
            except socket.timeout:
                continue
            except OSError:  # closed
                return

    def drain(self):
        """Takes what is queued now (the reader takes the rest as it comes)."""
        while True:
            try:
                self.messages.append(self.notify.recv(4096, socket.MSG_DONTWAIT).decode())
            except (BlockingIOError, socket.timeout):
                return
            except OSError:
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

    def connect(self, timeout=5):
        """A new session on the control socket."""
        s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        s.settimeout(timeout)
        s.connect(self.sock)
        return s

    def raw(self, data, timeout=5):
        s = self.connect(timeout)
        s.sendall(data)
        reply = read_line(s)
        s.close()
        return reply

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


def read_line(s):
    """One reply line from a session (what came before a timeout or the close, if less)."""
    reply = b""
    try:
        while not reply.endswith(b"\n"):
            chunk = s.recv(4096)
            if not chunk:
                break
            reply += chunk
    except socket.timeout:
        pass
    return reply.decode(errors="replace")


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




class FakeHiwin:
    """parapick-fake-hiwin on a free loopback port, logging every command that reaches the arm."""

    def __init__(self, d, *extra, speed_mm_s=2000):
        self.log_path = os.path.join(d, f"wire-{time.monotonic_ns()}.jsonl")
        # PARAPICK_FAKE_HIWIN: another build's fake, e.g. to run these tests against an older daemon.
        binary = os.environ.get("PARAPICK_FAKE_HIWIN") or os.path.join(os.path.dirname(PARAPICK), "parapick-fake-hiwin")
        self.p = subprocess.Popen([binary, "--port", "0", "--time-scale", "1", "--speed-mm-s", str(speed_mm_s),
                                   "--command-log", self.log_path, *extra],
                                  stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        line = self.p.stdout.readline()  # "parapick-fake-hiwin: serving on 127.0.0.1:PORT"
        if "serving on 127.0.0.1:" not in line:
            raise RuntimeError(f"parapick-fake-hiwin did not start: {line!r}")
        self.port = int(line.strip().rsplit(":", 1)[1])

    def cell(self, d, replace=()):
        """config/cell.fake-hiwin.yaml pointed at this controller, one frame a stop, with each
        (old, new) of `replace` done."""
        return behaviour_copy(f"{CONFIG}/cell.fake-hiwin.yaml", d, (("port: 15020 ", f"port: {self.port} "), *replace))

    def commands(self):
        try:
            lines = [json.loads(l) for l in open(self.log_path).read().splitlines() if l.strip()]
        except OSError:
            return []
        # The comparisons with time.time() would pass on any other clock, vacuously: refuse one.
        if lines and abs(lines[0]["t"] - time.time()) > 3600:
            raise RuntimeError(f"the command log's times are not wall-clock seconds: {lines[0]}")
        return lines

    def motion_after(self, t):
        """The motion commands (PTP triggers and coil writes) that reached the arm after time t."""
        return [c for c in self.commands() if c["t"] > t and (c["event"] == "ptp" or c["event"] == "coil")]

    def stops_after(self, t):
        return [c for c in self.commands() if c["t"] > t and c["event"] == "stop"]

    def wait_ptps(self, n, timeout=120):
        end = time.time() + timeout
        while time.time() < end:
            if sum(c["event"] == "ptp" for c in self.commands()) >= n:
                return True
            time.sleep(0.005)
        return False

    def close(self):
        if self.p.poll() is None:
            self.p.send_signal(signal.SIGTERM)
        try:
            self.p.wait(10)
        except subprocess.TimeoutExpired:
            self.p.kill()
            self.p.wait()
