#!/usr/bin/env bash
# Installs the Debian packages parapick needs to build and test — only those that are missing, so a
# second run does nothing. Needs root (or sudo) the first time.
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config ccache git
  libopencv-dev libopencv-contrib-dev libeigen3-dev libboost-dev libspdlog-dev libfmt-dev libyaml-cpp-dev libcli11-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  prometheus-cpp-dev         # drivers/metrics: the registry and its pull exposer (civetweb)
  # python3-pymodbus: the independent Modbus peer of the HIWIN driver tests; pymodbus.server imports
  # serial_asyncio, which --no-install-recommends leaves out (the peer tests would not start)
  python3 python3-pymodbus python3-serial-asyncio
  systemd dpkg-dev           # systemd-analyze and systemd-sysusers for the unit tests; dpkg-shlibdeps for the .deb
)
# --test: what only the test suite needs, kept out of the demo's install.
if [[ ${1:-} == --test ]]; then
  PACKAGES+=(chromium)       # headless: the review's HTML report is rendered and screenshotted
  PACKAGES+=(python3-seccomp)  # tests/systemd/confine.py: the unit's system call filter, rebuilt
  PACKAGES+=(clang-format)     # scripts/format-check.sh, the test command's first stage
  # tests/daemon/prometheus_test.py: a real server scrapes serve's metrics (its postinst starts no
  # service without systemd as PID 1; the test runs its own on a temporary directory)
  PACKAGES+=(prometheus)
fi

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if ((${#missing[@]} == 0)); then
  echo "install-deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi

SUDO=()
if [[ $(id -u) -ne 0 ]]; then
  command -v sudo >/dev/null || { echo "install-deps: need root or sudo to install: ${missing[*]}" >&2; exit 1; }
  SUDO=(sudo)
fi
echo "install-deps: installing ${missing[*]}"
"${SUDO[@]}" apt-get update -qq
DEBIAN_FRONTEND=noninteractive "${SUDO[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" </dev/null
