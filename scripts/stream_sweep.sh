#!/usr/bin/env bash
# Accuracy and update time of `canyon run --stream` (incremental smoother) against its Gauss-Newton
# passes per update and the scale of its relinearisation thresholds, on the bundled logs with ground
# truth (docs/smoothers.md). Usage:
#   scripts/stream_sweep.sh [BUILD] ["ITERATIONS"] ["SCALES"] ["SKIPS"]
# (defaults: build, "2 1", "1 2 4", "0": --relin-skip, 0 = the smoother's default). One line per run: filtered and smoothed horizontal RMSE (m, the
# tool's --truth statistics) and the update_us line. Pin it (taskset -c 1) for comparable times.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build}
ITERATIONS=${2:-2 1}
SCALES=${3:-1 2 4}
SKIPS=${4:-0}
canyon=$BUILD/examples/canyon
pixel5=$BUILD/tests/data/Pixel5_GnssLog.21o
[ -x "$canyon" ] || { echo "stream_sweep: $canyon not built" >&2; exit 2; }
[ -f "$pixel5" ] || { echo "stream_sweep: $pixel5 missing (it is decompressed when the tests are configured)" >&2; exit 2; }
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
sweep() {  # name, run arguments...
  local name=$1
  shift
  for it in $ITERATIONS; do
    for sc in $SCALES; do
      for sk in $SKIPS; do
        skip=()
        [[ $sk == 0 ]] || skip=(--relin-skip "$sk")  # 0: the smoother's own default
        r=$("$canyon" run "$@" --stream --smoother-iterations "$it" --relin-scale "$sc" "${skip[@]}" \
          --out "$out/$name.csv" 2> "$out/$name.err") || { echo "stream_sweep: $name failed: $(cat "$out/$name.err")" >&2; exit 1; }
        f=$(sed -n 's/^truth filtered: rmse_m=\([0-9.]*\).*/\1/p' <<< "$r")
        s=$(sed -n 's/^truth smoothed: rmse_m=\([0-9.]*\).*/\1/p' <<< "$r")
        u=$(grep -o 'update_us median=[0-9.]* p95=[0-9.]*' <<< "$r")
        echo "$name iterations=$it scale=$sc skip=$sk filtered_rmse_m=$f smoothed_rmse_m=$s $u"
      done
    done
  done
}
nav=data/nagoya-septentrio-static/base.nav
for sim in dense-urban campus; do
  sweep "$sim" --method FGO-PDR-CV-SMM --log "data/sim/$sim/gnss_log.txt" --nav "$nav" --truth "data/sim/$sim/truth.csv"
done
sweep pixel5 --method FGO-CV --obs "$pixel5" --nav data/gsdc-excerpts/rinex/nav/brdc1180.21n \
  --truth data/gsdc2021-pixel5/ground_truth.csv
