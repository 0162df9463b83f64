#!/usr/bin/env bash
# Does parapick serve still run under the unit's sandbox? Without systemd as PID 1 (as in CI) the
# sandbox is rebuilt by hand, each part as systemd 252 builds it:
#   mounts (util-linux): a private mount namespace where everything is read-only except the state,
#     log and runtime directories (ProtectSystem=strict), empty /tmp and /var/tmp (PrivateTmp), no
#     /root or /home (ProtectHome), a /proc that shows only the service's own processes and no
#     system files (ProtectProc=invisible, ProcSubset=pid), a private IPC namespace (PrivateIPC);
#   the user: unprivileged, no capabilities, no new privileges (User=, CapabilityBoundingSet=,
#     NoNewPrivileges=), UMask=0027;
#   seccomp (tests/systemd/confine.py, python3-seccomp): the system call filter with its EPERM,
#     MemoryDenyWriteExecute=yes and RestrictAddressFamilies=.
# Not rebuilt: the cgroup parts (IPAddressDeny/Allow, TasksMax, MemoryMax, DeviceAllow), which need
# systemd's own cgroup; `systemd-analyze verify` and `security` check the unit that sets them.
# Then a dry-run job runs through the control socket, and SIGTERM stops it with exit 0.
# Usage: hardening_test.sh PARAPICK SOURCE_DIR. Needs root (mount namespaces); every wait is bounded.
set -uo pipefail
PARAPICK=$1 SRC=$2
pass=0 fail=0
check() { if eval "$2"; then pass=$((pass + 1)); else fail=$((fail + 1)); echo "FAILED: $1"; fi; }

if [[ $(id -u) -ne 0 ]] || ! unshare --mount --ipc true 2>/dev/null; then
  echo "hardening: needs root and mount and IPC namespaces"; exit 1
fi
/usr/bin/python3 -c "import seccomp" 2>/dev/null || { echo "hardening: python3-seccomp is missing (scripts/install-deps.sh --test)"; exit 1; }
root=$(mktemp -d /run/parapick-hardening.XXXXXX)
trap 'kill -9 $pid 2>/dev/null; [[ -n ${KEEP:-} ]] || rm -rf "$root"' EXIT
chmod 755 "$root"
mkdir -p "$root"/{bin,etc,state,log,run}
# Copies, not the originals: the sandbox's empty /tmp would hide a build or a clone under /tmp.
cp "$PARAPICK" "$root/bin/parapick"
cp "$SRC/tests/systemd/confine.py" "$root/bin/confine.py"
cp "$SRC/config/cell.yaml" "$SRC/config/jobs/demo.yaml" "$root/etc/"
# Metrics on a loopback port: the listener must work under the system call filter (the unit's
# IPAddressAllow=localhost is a cgroup part, not rebuilt here; systemd-analyze checks the unit).
mport=$(/usr/bin/python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
printf '\nmetrics: {listen: "127.0.0.1:%s"}\n' "$mport" >>"$root/etc/cell.yaml"
chown nobody:nogroup "$root"/{state,log,run}

unshare --mount --ipc --propagation private -- bash -c '
  root=$1
  for d in state log run; do mount --bind "$root/$d" "$root/$d"; done
  mount -t tmpfs -o mode=1777 tmpfs /tmp
  mount -t tmpfs -o mode=1777 tmpfs /var/tmp
  mount -t tmpfs -o ro,mode=0 tmpfs /root
  [[ -d /home ]] && mount -t tmpfs -o ro,mode=0 tmpfs /home
  awk "{print \$2}" /proc/self/mounts | while read -r m; do
    case $m in /proc*|/sys*|/dev*|/tmp|/var/tmp|"$root"/state|"$root"/log|"$root"/run) ;; *) mount -o remount,bind,ro "$m" 2>/dev/null ;; esac
  done
  mount -t proc -o hidepid=invisible,subset=pid proc /proc
  drop=(setpriv --no-new-privs --reuid nobody --regid nogroup --clear-groups --inh-caps=-all --bounding-set=-all)
  # The sandbox holds: these must fail for the daemon user.
  "${drop[@]}" touch "$root/etc/probe" 2>/dev/null && echo "LEAK: wrote the configuration directory" >&2
  "${drop[@]}" touch /usr/probe 2>/dev/null && echo "LEAK: wrote /usr" >&2
  "${drop[@]}" ls /root/ >/dev/null 2>&1 && [[ -n $(ls -A /root) ]] && echo "LEAK: /root visible" >&2
  "${drop[@]}" test -e /proc/1 && echo "LEAK: another user'"'"'s process visible in /proc" >&2
  "${drop[@]}" test -e /proc/cpuinfo && echo "LEAK: /proc/cpuinfo visible (ProcSubset=pid)" >&2
  # Each filter refuses what it must, with the errno systemd gives: W+X memory (EPERM), a call of
  # @resources that the user could make otherwise (raising its own niceness: EPERM), a socket family
  # outside the list that needs no privilege (netlink: EAFNOSUPPORT).
  probe="
import errno, mmap, os, socket
def refused(f, code):
    try:
        f()
    except OSError as e:
        return e.errno == code
    return False
print(refused(lambda: mmap.mmap(-1, 4096, prot=7), errno.EPERM), refused(lambda: os.nice(1), errno.EPERM),
      refused(lambda: socket.socket(socket.AF_NETLINK, socket.SOCK_RAW), errno.EAFNOSUPPORT))"
  seen=$("${drop[@]}" /usr/bin/python3 "$root/bin/confine.py" /usr/bin/python3 -c "$probe" 2>&1)
  [[ $seen == "True True True" ]] || echo "LEAK: the filters let through (W+X, nice, netlink refused?): $seen" >&2
  umask 0027
  exec "${drop[@]}" /usr/bin/python3 "$root/bin/confine.py" "$root/bin/parapick" serve --cell "$root/etc/cell.yaml" --job "$root/etc/demo.yaml" --dry-run \
    --socket "$root/run/control.sock" --state-dir "$root/state" --log-dir "$root/log"
' bash "$root" 2>"$root/serve.err" &
pid=$!

ctl() { timeout 20 "$PARAPICK" ctl --socket "$root/run/control.sock" "$@" 2>/dev/null; }
# Every wait also ends when the daemon has died: its stderr is shown below.
for _ in $(seq 600); do [[ -S $root/run/control.sock ]] && ctl status | grep -q '"ok":true' && break; kill -0 $pid 2>/dev/null || break; sleep 0.1; done
check "serve starts in the sandbox" 'ctl status | grep -q "\"state\":\"ready\""'
check "runs as the unprivileged user, no capabilities, no new privileges" \
  '[[ $(awk "/^Uid:/{print \$2}" /proc/$pid/status) == 65534 ]] && grep -q "^CapEff:.0000000000000000" /proc/$pid/status && grep -q "^NoNewPrivs:.1" /proc/$pid/status'
check "the daemon runs under the system call filter, MemoryDenyWriteExecute and RestrictAddressFamilies" \
  'grep -q "^Seccomp:.2" /proc/$pid/status && [[ $(awk "/^Seccomp_filters:/{print \$2}" /proc/$pid/status) -ge 3 ]]'
check "the sandbox holds (no write to the configuration or /usr, no /root, no other process, no W+X memory)" '! grep -q LEAK "$root/serve.err"'
ctl start 1 >/dev/null
for _ in $(seq 1200); do ctl status | grep -q '"detail":"job done"' && break; kill -0 $pid 2>/dev/null || break; sleep 0.1; done
check "a dry-run job runs to the end" 'ctl status | grep -q "\"succeeded\":3"'
check "metrics: the loopback listener serves /metrics in the sandbox, the job counted" \
  '/usr/bin/python3 -c "import sys, urllib.request; t = urllib.request.urlopen(\"http://127.0.0.1:$mport/metrics\", timeout=5).read().decode(); sys.exit(0 if t.count(\"parapick_operations_total{outcome=\\\"ok\\\"\") == 3 else 1)"'
check "state written in the state directory, nothing for others, the group only reads (UMask 0027)" \
  'grep -q "\"phase\": \"done\"" "$root/state/state.json" && [[ $(stat -c %a "$root/state/state.json") == 6[04]0 ]]'
check "events written in the log directory, not writable by the group" 'ls "$root"/log/events-*.jsonl >/dev/null 2>&1 && grep -q operation_end "$root"/log/events-*.jsonl && [[ $(stat -c %a "$(ls "$root"/log/events-*.jsonl | head -1)") == 6[04]0 ]]'
kill -TERM $pid
for _ in $(seq 600); do kill -0 $pid 2>/dev/null || break; sleep 0.1; done
wait $pid; rc=$?
check "SIGTERM: exit 0" '[[ $rc == 0 ]]'
[[ $fail -eq 0 ]] || sed -n 1,40p "$root/serve.err"
echo "hardening: $pass passed, $fail failed"
exit $((fail > 0))
