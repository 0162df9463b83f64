#!/usr/bin/env bash
# Builds the Debian package: build/parapick_VERSION_ARCH.deb (binaries, unit, sysusers file,
# example configuration). Install it with: sudo apt install ./build/parapick_*.deb
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
scripts/build.sh -DCMAKE_INSTALL_PREFIX=/usr
(cd "${BUILD_DIR:-build}" && cpack -G DEB)
ls -1 "${BUILD_DIR:-build}"/parapick_*.deb
