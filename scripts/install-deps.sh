#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# Installs every Debian 12 package salient needs to build, test and benchmark.
# Idempotent: packages already present are not touched, and nothing is
# downloaded when everything is installed.
set -euo pipefail

packages=(
  # toolchain
  g++ cmake ninja-build ccache pkg-config git
  # libraries
  libcgal-dev libgmp-dev libmpfr-dev libeigen3-dev libtbb-dev
  libboost-graph-dev libsqlite3-dev libsodium-dev nlohmann-json3-dev
  libcli11-dev libpng-dev libcpp-httplib-dev libspectra-dev
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev python3
  # browser test of the web interface (tests/web/browser_test.py)
  chromium
  # benchmark cross-check
  python3-numpy python3-scipy
  # fuzzing (clang's libFuzzer runtime) and lint
  clang libclang-rt-14-dev clang-format clang-tidy
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

echo "install-deps: installing ${missing[*]}" >&2
SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  SUDO="sudo"
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
