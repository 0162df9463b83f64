#!/usr/bin/env bash
# The unit file, the sysusers file and the install layout. Usage: unit_test.sh BUILD_DIR SOURCE_DIR
set -uo pipefail
BUILD=$1
SRC=$2
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
passed=0
failed=0
check() {
  local name=$1
  shift
  if "$@" >"$TMP/out" 2>&1; then passed=$((passed + 1)); else failed=$((failed + 1)); echo "FAILED: $name"; sed 's/^/  /' "$TMP/out" | head -10; fi
}

# systemd-analyze verify needs the ExecStart binary to exist: point it at this build's.
sed "s|ExecStart=[^ ]*/parapick |ExecStart=$BUILD/bin/parapick |" "$BUILD/systemd/parapick.service" >"$TMP/parapick.service"
check "systemd-analyze verify" systemd-analyze verify "$TMP/parapick.service"
check "verify printed nothing" test ! -s "$TMP/out"
check "Type=notify" grep -q "^Type=notify$" "$TMP/parapick.service"
check "watchdog" grep -q "^WatchdogSec=" "$TMP/parapick.service"
for key in Restart=on-failure User=parapick SupplementaryGroups=video StateDirectory=parapick LogsDirectory=parapick \
  RuntimeDirectory=parapick ConfigurationDirectory=parapick NoNewPrivileges=yes ProtectSystem=strict ProtectHome=yes \
  PrivateTmp=yes "RestrictAddressFamilies=AF_UNIX AF_INET AF_INET6" RestartPreventExitStatus=2 UMask=0027 \
  LimitNOFILE=1024 StartLimitBurst=5 MemoryDenyWriteExecute=yes ProtectProc=invisible ProcSubset=pid PrivateIPC=yes \
  RemoveIPC=yes PrivateMounts=yes "SystemCallFilter=~@privileged @resources" IPAddressDeny=any IPAddressAllow=localhost; do
  check "unit has $key" grep -qx -- "$key" "$TMP/parapick.service"
done
# The exposure score systemd computes for the unit (0 is a fully confined service, 10 none at all).
score() {
  systemd-analyze security --offline=yes "$TMP/parapick.service" 2>&1 | sed -n 's/.*Overall exposure level for parapick.service: \([0-9.]*\).*/\1/p'
}
check "systemd-analyze security: exposure at most 1.5 (it is $(score))" awk -v s="$(score)" 'BEGIN { exit !(s != "" && s <= 1.5) }'
check "sysusers dry run" systemd-sysusers --dry-run "$SRC/systemd/parapick.sysusers.conf"

# cmake --install puts everything where a Debian system expects it.
check "cmake --install into a staging root" env DESTDIR="$TMP/root" cmake --install "$BUILD"
for f in usr/bin/parapick usr/bin/parapick-fake-hiwin usr/lib/systemd/system/parapick.service usr/lib/sysusers.d/parapick.conf \
  etc/parapick/cell.yaml usr/share/parapick/examples/jobs/demo.yaml usr/share/doc/parapick/README.md; do
  check "installed $f" test -e "$TMP/root/$f"
done
check "installed unit runs the installed binary" grep -q "^ExecStart=/usr/bin/parapick serve --cell /etc/parapick/cell.yaml" \
  "$TMP/root/usr/lib/systemd/system/parapick.service"

echo "systemd: $passed passed, $failed failed"
[[ $failed -eq 0 ]]
