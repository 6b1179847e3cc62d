#!/usr/bin/env bash
# canyon's main job on the bundled data: builds the canyon tool, then runs `canyon compare` (every
# method against ground truth, with the HTML report) on the simulated dense-urban scenario, the
# simulated campus scenario, the two replay scenarios (a real IMU walk with simulated GNSS), the real
# GSDC Pixel 5 drive and the real smartLoc Berlin drive. Results in out/<dataset>/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
BUILD=${BUILD:-build-demo}
cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DCANYON_BUILD_TESTS=OFF -DCANYON_BUILD_BENCHMARKS=OFF \
      -DCANYON_BUILD_EXAMPLES=ON > /dev/null
cmake --build "$BUILD" -j2 --target canyon_tool
CANYON="$BUILD/examples/canyon"
OUT=${OUT:-out}
mkdir -p "$OUT"
for scen in dense-urban campus; do
  echo "== simulated $scen scenario (data/sim/$scen)"
  "$CANYON" compare --log "data/sim/$scen/gnss_log.txt" --nav data/nagoya-septentrio-static/base.nav \
    --truth "data/sim/$scen/truth.csv" --out "$OUT/$scen"
done
for scen in replay-dense-urban replay-campus; do
  echo "== $scen: a real hand-held IMU walk (data/walk-imu-rtk) with GNSS simulated along its RTK track (data/sim/$scen)"
  mkdir -p "$OUT/$scen-input"
  xz -dc "data/sim/$scen/gnss_log.txt.xz" > "$OUT/$scen-input/gnss_log.txt"
  "$CANYON" compare --log "$OUT/$scen-input/gnss_log.txt" --nav data/nagoya-septentrio-static/base.nav \
    --truth "data/sim/$scen/truth.csv" --out "$OUT/$scen"
done
echo "== GSDC 2021 Pixel 5 drive, Mountain View (real data; no IMU in this recording)"
xz -dc data/gsdc2021-pixel5/Pixel5_GnssLog.21o.xz > "$OUT/Pixel5_GnssLog.21o"
"$CANYON" compare --obs "$OUT/Pixel5_GnssLog.21o" --nav data/gsdc-excerpts/rinex/nav/brdc1180.21n \
  --truth data/gsdc2021-pixel5/ground_truth.csv --out "$OUT/pixel5"
echo "== smartLoc Berlin Potsdamer Platz drive (real data, u-blox in a car, dense urban canyon; no IMU)"
xz -dc data/smartloc-berlin/Berlin_Potsdamer_Platz_Input.txt.xz > "$OUT/Berlin_Potsdamer_Platz_Input.txt"
xz -dc data/smartloc-berlin/Berlin_Potsdamer_Platz_GT.txt.xz > "$OUT/Berlin_Potsdamer_Platz_GT.txt"
"$CANYON" compare --smartloc "$OUT/Berlin_Potsdamer_Platz_Input.txt" --truth "$OUT/Berlin_Potsdamer_Platz_GT.txt" \
  --out "$OUT/berlin"
echo "reports: $OUT/dense-urban/report.html $OUT/campus/report.html $OUT/replay-dense-urban/report.html" \
  "$OUT/replay-campus/report.html $OUT/pixel5/report.html $OUT/berlin/report.html"
