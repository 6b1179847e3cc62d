#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Measures every table of docs/results.md on the bundled data and writes them into the document's
# generated blocks (scripts/fill-doc.sh): the paper's methods on each data set, the paper's profile
# and canyon's additions one at a time, the replay scenarios with the stride scale held, the Berlin
# sensitivity sweep, the covariance consistency with and without the variance factor, single-point positioning beside RTKLIB's rnx2rtkp, and the PDR figures of the
# real-IMU walk and the Oxford step-counter recordings; also the PDR, calibration and streaming blocks
# of docs/pdr.md and docs/smoothers.md, and the ionosphere and weighting options' tables of
# docs/ionosphere.md and docs/weighting.md.
#   scripts/results.sh [--only "methods consistency profile replay berlin spp pdr gnss sim stream options"]
# Builds the tool and the test programs it needs in ${BUILD:-build-results}/; work files and the
# fragments in ${OUT:-out/results}/. Needs rnx2rtkp (Debian package rtklib) for the spp block;
# CANYON_OXFORD_DIR=<checkout of github.com/Oxford-step-counter/DataSet> adds the whole data set's
# step counts (pdr-oxford-all).
set -euo pipefail
cd "$(dirname "$0")/.."
ONLY="methods consistency profile replay berlin spp pdr gnss sim stream options"
if [[ ${1:-} == --only ]]; then ONLY=$2; fi
want() { [[ " $ONLY " == *" $1 "* ]]; }
BUILD=${BUILD:-build-results}
OUT=${OUT:-out/results}
FRAG=$OUT/fragments
mkdir -p "$OUT" "$FRAG"
# an existing build folder (e.g. scripts/test.sh's build/) is used as it is configured
[[ -f $BUILD/CMakeCache.txt ]] ||
  cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DCANYON_BUILD_TESTS=ON -DCANYON_BUILD_EXAMPLES=ON \
        -DCANYON_BUILD_BENCHMARKS=OFF > /dev/null
targets=(canyon_tool)
want spp && targets+=(spp_compare)
want pdr && targets+=(pdr_test methods_pipeline_test factors_test)
want gnss && targets+=(gnss_test)
want sim && targets+=(sim_test)
want options && targets+=(spp_test)
cmake --build "$BUILD" -j2 --target "${targets[@]}" > /dev/null
CANYON=$BUILD/examples/canyon
NAV=data/nagoya-septentrio-static/base.nav

xz -dc data/gsdc2021-pixel5/Pixel5_GnssLog.21o.xz > "$OUT/Pixel5_GnssLog.21o"
xz -dc data/smartloc-berlin/Berlin_Potsdamer_Platz_Input.txt.xz > "$OUT/berlin_input.txt"
xz -dc data/smartloc-berlin/Berlin_Potsdamer_Platz_GT.txt.xz > "$OUT/berlin_gt.txt"
for p in dense-urban campus; do xz -dc "data/sim/replay-$p/gnss_log.txt.xz" > "$OUT/replay-$p.txt"; done
# name | canyon compare input arguments
datasets=(
  "sim-dense-urban|--log data/sim/dense-urban/gnss_log.txt --nav $NAV --truth data/sim/dense-urban/truth.csv"
  "sim-campus|--log data/sim/campus/gnss_log.txt --nav $NAV --truth data/sim/campus/truth.csv"
  "replay-dense-urban|--log $OUT/replay-dense-urban.txt --nav $NAV --truth data/sim/replay-dense-urban/truth.csv"
  "replay-campus|--log $OUT/replay-campus.txt --nav $NAV --truth data/sim/replay-campus/truth.csv"
  "pixel5|--obs $OUT/Pixel5_GnssLog.21o --nav data/gsdc-excerpts/rinex/nav/brdc1180.21n --truth data/gsdc2021-pixel5/ground_truth.csv"
  "berlin|--smartloc $OUT/berlin_input.txt --truth $OUT/berlin_gt.txt"
)
args_of() { local d; for d in "${datasets[@]}"; do [[ ${d%%|*} == "$1" ]] && { echo "${d#*|}"; return; }; done; }

compare() {  # dir, arguments...: canyon compare, its console table kept in dir.txt
  local dir=$1
  shift
  mkdir -p "$(dirname "$dir")"
  "$CANYON" compare "$@" --out "$dir" > "$dir.txt" 2>&1 || { echo "canyon compare failed: $* (see $dir.txt)" >&2; exit 1; }
}
# summary.csv -> the paper's table (methods not run: the reason the tool printed)
methods_table() {  # dir
  echo "| method | RMSE (m) | MEAN (m) | STD (m) | MAX (m) | availability | RMSE improvement over FGO |"
  echo "|---|---|---|---|---|---|---|"
  awk -F, 'FILENAME == ARGV[1] { if (match($0, / not run: .*/)) { split($0, w, " "); note[w[1]] = substr($0, RSTART + 10) }; next }
           FNR == 1 { next }
           $2 == "" || $2 == "nan" { printf "| %s | not run: %s | | | | | |\n", $1, note[$1]; next }
           { imp = ($7 == "" || $7 == "nan") ? "/" : sprintf("%.1f %%", $7)
             printf "| %s | %.2f | %.2f | %.2f | %.2f | %.3f | %s |\n", $1, $2, $3, $4, $5, $6, imp }' \
    "$1.txt" "$1/summary.csv"
}
# median of the stride_scale column of a pdr_calibration CSV (one row per calibration block)
median_scale() {
  awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) c[$i] = i; next } { print $c["stride_scale"] }' "$1" | sort -g |
    awk '{ v[++n] = $1 } END { if (n) printf "%.2f", v[int((n + 1) / 2)] }'
}
rmse_of() { awk -F, -v m="$2" 'NR > 1 && $1 == m { printf "%.2f", $2 }' "$1/summary.csv"; }

if want methods; then
  for d in "${datasets[@]}"; do
    name=${d%%|*}
    echo "results: methods on $name"
    # shellcheck disable=SC2086  # word lists
    compare "$OUT/methods/$name" ${d#*|}
    methods_table "$OUT/methods/$name" > "$FRAG/methods-$name.md"
  done
fi

# summary.csv -> percentiles, vertical error and covariance consistency (by column name) of the
# single-point, snapshot, filter and two smoothed methods
consistency_rows() {  # dir, data set name, covariance setting
  awk -F, -v d="$2" -v cv="$3" 'NR == 1 { for (i = 1; i <= NF; ++i) c[$i] = i; next }
    $c["rmse_m"] == "" || $1 !~ /^(WLS|FGO|EKF-PDR|FGO-CV-SMM|FGO-PDR-CV-SMM)$/ { next }
    function f(x, p) { return x == "" ? "—" : sprintf(p, x) }
    { printf "| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |\n", d, $1, cv, f($c["p50_m"], "%.2f"),
        f($c["p95_m"], "%.2f"), f($c["rmse_up_m"], "%.2f"), f($c["mean_up_m"], "%+.2f"),
        f($c["within_1sigma_ellipse"] * 100, "%.1f %%"), f($c["within_2sigma_ellipse"] * 100, "%.1f %%"),
        f($c["within_sigma_h"] * 100, "%.1f %%"), f($c["within_sigma_up"] * 100, "%.1f %%") }' "$1/summary.csv"
}
if want consistency; then
  {
    echo "| data set | method | covariance | P50 (m) | P95 (m) | RMSE up (m) | mean up (m) | in 1-σ ellipse | in 2-σ ellipse | error ≤ sigma_h | \|up\| ≤ sigma_up |"
    echo "|---|---|---|---|---|---|---|---|---|---|---|"
    for d in "${datasets[@]}"; do
      name=${d%%|*}
      echo "results: covariance consistency on $name" >&2
      for cv in correlated variance_factor raw; do
        # shellcheck disable=SC2086  # word lists
        compare "$OUT/consistency/$name-$cv" ${d#*|} --set covariance=$cv
        consistency_rows "$OUT/consistency/$name-$cv" "$name" "$cv"
      done
    done
  } > "$FRAG/consistency.md"
fi

if want replay; then
  # the control: the same walk in the open-sky preset (no buildings), made as the bundled replays are
  "$CANYON" simulate --replay-imu data/walk-imu-rtk/imu_1730.csv --trajectory data/walk-imu-rtk/gnss_1730_sf.pos \
    --preset open-sky --nav "$NAV" --seed 11 --rotate-deg 0 --out "$OUT/replay-open-sky" > "$OUT/replay-open-sky.txt"
  datasets+=("replay-open-sky|--log $OUT/replay-open-sky/gnss_log.txt --nav $NAV --truth $OUT/replay-open-sky/truth.csv")
  {
    echo "| scenario | FGO-CV-SMM | FGO-PDR-CV-SMM | FGO-PDR-CV-SMM, \`pdr_calibration=heading\` | stride scale estimated (median) |"
    echo "|---|---|---|---|---|"
    for name in replay-dense-urban replay-campus replay-open-sky; do
      echo "results: replay $name with the stride scale held" >&2
      # shellcheck disable=SC2046
      compare "$OUT/replay/$name" $(args_of "$name") --methods WLS,FGO-CV-SMM,FGO-PDR-CV-SMM
      compare "$OUT/replay/$name-heading" $(args_of "$name") --methods FGO-PDR-CV-SMM --set pdr_calibration=heading
      scale=$(median_scale "$OUT/replay/$name/pdr_calibration/FGO-PDR-CV-SMM.csv")
      echo "| $name | $(rmse_of "$OUT/replay/$name" FGO-CV-SMM) | $(rmse_of "$OUT/replay/$name" FGO-PDR-CV-SMM) |" \
           "$(rmse_of "$OUT/replay/$name-heading" FGO-PDR-CV-SMM) | ${scale:-—} |"
    done
  } > "$FRAG/replay-calibration.md"
  for name in replay-dense-urban replay-campus replay-open-sky; do  # how much the GNSS-only tracks shrink
    truth=$(args_of "$name" | sed 's/.*--truth \([^ ]*\).*/\1/')
    python3 scripts/track_shrinkage.py "$truth" "$name/WLS=$OUT/replay/$name/tracks/WLS.csv" \
      "$name/FGO-CV-SMM=$OUT/replay/$name/tracks/FGO-CV-SMM.csv" | sed 's/^/    /'
  done > "$FRAG/replay-shrinkage.md"
fi

if want profile; then
  echo "results: the paper's profile and canyon's additions (scripts/profile-steps.sh)"
  OUT=$OUT/profile-steps bash scripts/profile-steps.sh "$CANYON" | sed '1{/^$/d}' > "$FRAG/profile-steps.md"
fi

if want berlin; then
  echo "results: Berlin sensitivity sweep"
  settings=("" kernel=none kernel=huber:1.345 kernel=cauchy:1 kernel=geman-mcclure:2 kernel=dcs:2
            elevation_mask_deg=25 cn0_mask_dbhz=30 cv_sigma_mps=0.2 cv_sigma_mps=2)
  {
    echo "| setting | WLS RMSE / MAX (availability) | FGO RMSE / MAX (availability) | FGO-CV RMSE / MAX (availability) |"
    echo "|---|---|---|---|"
    i=0
    for s in "${settings[@]}"; do
      dir=$OUT/berlin-sweep/$i
      # shellcheck disable=SC2046
      compare "$dir" $(args_of berlin) --methods WLS,FGO,FGO-CV ${s:+--set "$s"}
      awk -F, -v s="${s:-defaults}" 'NR > 1 { c[$1] = sprintf("%.2f / %.2f (%.3f)", $2, $5, $6) }
        END { printf "| %s | %s | %s | %s |\n", s, c["WLS"], c["FGO"], c["FGO-CV"] }' "$dir/summary.csv"
      i=$((i + 1))
    done
  } > "$FRAG/berlin-sensitivity.md"
fi

if want spp; then
  echo "results: single-point positioning beside rnx2rtkp"
  command -v rnx2rtkp > /dev/null || { echo "results: rnx2rtkp missing (apt-get install -y rtklib)" >&2; exit 1; }
  { echo '```'; sh tests/spp/compare_rnx2rtkp.sh "$BUILD" | sed "s|$PWD/||g"; echo '```'; } > "$FRAG/spp-rnx2rtkp.md"
  { echo '```'; bash tests/tool/same_epoch_rnx2rtkp.sh "$CANYON" "$OUT/Pixel5_GnssLog.21o" "$OUT/same-epoch" |
      sed "s|$PWD/||g"; echo '```'; } > "$FRAG/pixel5-same-epoch.md"
fi

if want pdr; then
  echo "results: PDR on the real-IMU walk and the Oxford recordings, the in-graph calibration"
  pdr_lines() {  # test binary, gtest filter, line prefix
    "$1" --gtest_filter="$2" 2>&1 | grep -E "^\[ *$3\]" | sed 's/^/    /'
  }
  pdr=$BUILD/tests/pdr/pdr_test
  pdr_lines "$pdr" 'Walk.*' walk > "$FRAG/pdr-walk.md"
  pdr_lines "$pdr" 'HeadingReal*' heading > "$FRAG/pdr-heading.md"
  pdr_lines "$pdr" 'Stationarity.*:Gait.*' gait > "$FRAG/pdr-gait.md"
  pdr_lines "$pdr" '*OxfordSteps*' oxford > "$FRAG/pdr-oxford.md"
  if [[ -n ${CANYON_OXFORD_DIR:-} ]]; then  # a checkout of the whole data set; its .xz files are decompressed here
    rm -rf "$OUT/oxford" && cp -r "$CANYON_OXFORD_DIR" "$OUT/oxford" && find "$OUT/oxford" -name '*.xz' -exec xz -d {} +
    CANYON_OXFORD_DIR=$OUT/oxford pdr_lines "$pdr" 'OxfordFullDataSet.*' oxford-all | grep recordings \
      > "$FRAG/pdr-oxford-all.md" || { echo "results: no Oxford recording under $CANYON_OXFORD_DIR" >&2; exit 1; }
  fi
  {
    printf '    '; "$BUILD/tests/methods/methods_pipeline_test" --gtest_filter='PdrCalibrationSim.*' 2>&1 | grep -E '^campus'
    printf '    '; "$BUILD/tests/factors/factors_test" --gtest_filter='PdrCalibration.Recovers*' 2>&1 | grep -E '^calibrated'
    printf '    '; "$BUILD/tests/factors/factors_test" --gtest_filter='PdrCalibration.DopplerSpeed*' 2>&1 | grep -E '^GNSS track'
  } > "$FRAG/pdr-calibration-tests.md"
  pdr_methods=(FGO-PDR FGO-PDR-SMM FGO-PDR-CV FGO-PDR-CV-SMM)
  {
    echo "| scenario | pdr_calibration | FGO-PDR | FGO-PDR-SMM | FGO-PDR-CV | FGO-PDR-CV-SMM | stride scale (median) |"
    echo "|---|---|---|---|---|---|---|"
    for name in sim-dense-urban sim-campus replay-dense-urban replay-campus; do
      for cal in none heading scale_heading; do
        dir=$OUT/calibration/$name-$cal
        row="| $name | $cal |"
        mkdir -p "$(dirname "$dir")"
        # shellcheck disable=SC2046
        if "$CANYON" compare $(args_of "$name") --out "$dir" --methods "$(IFS=,; echo "${pdr_methods[*]}")" \
             --set pdr_calibration=$cal > "$dir.txt" 2>&1; then
          for m in "${pdr_methods[@]}"; do v=$(rmse_of "$dir" "$m"); row+=" ${v:-—} |"; done
        else  # refused: device-relative headings without the estimated offset
          grep -q "relative to the device" "$dir.txt" || { echo "canyon compare failed (see $dir.txt)" >&2; exit 1; }
          row+=" — | — | — | — |"
        fi
        f=$dir/pdr_calibration/FGO-PDR-CV-SMM.csv
        scale=—
        [[ -f $f ]] && scale=$(median_scale "$f")
        echo "$row $scale |"
      done
    done
  } > "$FRAG/pdr-calibration.md"
fi

# the figures a test prints beside what it asserts (every line that is not GoogleTest's own)
printed() {  # test binary, gtest filter -> indented lines
  "$1" --gtest_filter="$2" 2>&1 | grep -vE '^(\[|Note: |Running main|$)' | sed 's/^/    /'
}
if want gnss; then
  echo "results: satellite states, corrections and the readers against independent references"
  printed "$BUILD/tests/gnss/gnss_test" \
    'KeplerEphemeris.*:GlonassEphemeris.*:EphemerisStore.*:SatelliteState.*:BroadcastVsPrecise.*:AtmosphereTest.*:PseudorangeModel.*' \
    > "$FRAG/gnss-oracles.md"
fi
if want sim; then
  echo "results: the simulator's own checks"
  printed "$BUILD/tests/sim/sim_test" '*' > "$FRAG/sim-checks.md"
fi

# the options of docs/ionosphere.md and docs/weighting.md against the defaults: horizontal RMSE and
# GSDC score per method, one column pair per setting
option_table() {  # key, value, data set names...
  local key=$1 value=$2 name
  shift 2
  echo "| data | method | RMSE, default | RMSE, $key=$value | GSDC score, default | GSDC score, $key=$value |"
  echo "|---|---|---|---|---|---|"
  for name in "$@"; do
    awk -F, -v d="$name" 'FNR == 1 { for (i = 1; i <= NF; ++i) c[$i] = i; next }
      $c["rmse_m"] == "" { next }
      FILENAME == ARGV[1] { r[$1] = $c["rmse_m"]; g[$1] = $c["gsdc_score_m"]; order[++n] = $1; next }
      { r2[$1] = $c["rmse_m"]; g2[$1] = $c["gsdc_score_m"] }
      END { for (k = 1; k <= n; ++k) { m = order[k]
              printf "| %s | %s | %.2f m | %.2f m | %.2f m | %.2f m |\n", (k == 1 ? d : ""), m, r[m], r2[m], g[m], g2[m] } }' \
      "$OUT/options/$name-default/summary.csv" "$OUT/options/$name-$key/summary.csv"
  done
}
if want options; then
  echo "results: the ionosphere and pseudorange-weighting options"
  for run in "pixel5|WLS,FGO,FGO-CV,FGO-CV-SMM,FGO-TDCP-CV-SMM" "berlin|WLS,FGO,FGO-CV" \
             "sim-dense-urban|WLS,FGO-CV-SMM,FGO-PDR-CV-SMM"; do
    name=${run%%|*}
    # shellcheck disable=SC2046  # word lists
    compare "$OUT/options/$name-default" $(args_of "$name") --methods "${run#*|}"
    [[ $name == pixel5 ]] &&
      compare "$OUT/options/$name-ionosphere" $(args_of "$name") --methods "${run#*|}" --set ionosphere=dual_frequency
    compare "$OUT/options/$name-pseudorange_weighting" $(args_of "$name") --methods "${run#*|}" \
      --set pseudorange_weighting=cn0
  done
  option_table ionosphere dual_frequency pixel5 > "$FRAG/options-ionosphere.md"
  option_table pseudorange_weighting cn0 pixel5 berlin sim-dense-urban > "$FRAG/options-weighting.md"
  printed "$BUILD/tests/spp/spp_test" 'DualFrequencyIonosphere.*' > "$FRAG/options-ionosphere-spp.md"
  printed "$BUILD/tests/spp/spp_test" 'Cn0Weighting.*' > "$FRAG/options-weighting-fit.md"
fi

if want stream; then
  echo "results: the streaming smoothers on the bundled logs (scripts/stream_sweep.sh)"
  bash scripts/stream_sweep.sh "$BUILD" 2 1 0 | sed 's/^/    /' > "$FRAG/stream-sweep.md"
fi

for doc in docs/results.md docs/pdr.md docs/smoothers.md docs/ionosphere.md docs/weighting.md; do
  bash scripts/fill-doc.sh "$doc" "$FRAG"
done
echo "results: fragments in $FRAG; docs/results.md, pdr.md, smoothers.md, ionosphere.md and weighting.md updated"
