#!/usr/bin/env bash
# Installs everything canyon's build, tests, benchmarks and demo need, from Debian's packages.
# Safe to run again; needs root (or sudo).
set -euo pipefail
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
pkgs=(
  build-essential cmake pkg-config xz-utils
  libeigen3-dev libsuitesparse-dev          # the library's only dependencies
  libgtest-dev libgmock-dev libbenchmark-dev # tests and benchmarks
  libcli11-dev nlohmann-json3-dev            # the canyon tool
  libceres-dev                               # optional peer in the benchmarks
  rtklib                                     # rnx2rtkp: independent SPP reference in tests
  chromium                                   # headless browser for the HTML report test
)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
