#!/usr/bin/env bash
# The paper's configuration and canyon's additions one at a time (docs/results.md, "The paper's
# profile and canyon's additions"): runs `canyon compare` with `--set profile=paper`, then the same
# with one key of canyon's profile switched on, then canyon's own profile, on the bundled simulated
# scenarios, the real-IMU replay scenarios and the real GSDC Pixel 5 and smartLoc Berlin drives
# (no IMU: the PDR rows repeat the one before), and prints one markdown table of
# RMSE (m) per data set. Usage: scripts/profile-steps.sh [canyon binary] (default: builds one in
# build-demo/ as scripts/demo.sh does). Work files in ${OUT:-out/profile-steps}/.
set -euo pipefail
cd "$(dirname "$0")/.."
CANYON=${1:-}
if [[ -z "$CANYON" ]]; then
  BUILD=${BUILD:-build-demo}
  cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DCANYON_BUILD_TESTS=OFF -DCANYON_BUILD_BENCHMARKS=OFF \
        -DCANYON_BUILD_EXAMPLES=ON > /dev/null
  cmake --build "$BUILD" -j2 --target canyon_tool > /dev/null
  CANYON="$BUILD/examples/canyon"
fi
OUT=${OUT:-out/profile-steps}
mkdir -p "$OUT"
xz -dc data/gsdc2021-pixel5/Pixel5_GnssLog.21o.xz > "$OUT/Pixel5_GnssLog.21o"
xz -dc data/smartloc-berlin/Berlin_Potsdamer_Platz_Input.txt.xz > "$OUT/berlin_input.txt"
xz -dc data/smartloc-berlin/Berlin_Potsdamer_Platz_GT.txt.xz > "$OUT/berlin_gt.txt"
for p in dense-urban campus; do xz -dc "data/sim/replay-$p/gnss_log.txt.xz" > "$OUT/replay-$p.txt"; done

# step name | --set arguments (after profile=paper)
steps=(
  "paper|"
  "+ clock_model=drift|--set clock_model=drift"
  "+ pseudorange_model_variance=true|--set pseudorange_model_variance=true"
  "+ doppler_sigma_source=reported|--set doppler_sigma_source=reported"
  "+ kernel=cauchy:2|--set kernel=cauchy:2"
  "+ fgo_doppler=tight, fgo_kernel=same|--set fgo_doppler=tight --set fgo_kernel=same"
  "+ pdr_step_rule=gait|--set pdr_step_rule=gait"
  "+ pdr_step_rule=gait, pdr_stride_k=0.57|--set pdr_step_rule=gait --set pdr_stride_k=0.57"
  "+ the two above, pdr_heading=device_yaw, pdr_use_gyroscope=true|--set pdr_step_rule=gait --set pdr_stride_k=0.57 --set pdr_heading=device_yaw --set pdr_use_gyroscope=true"
  "+ the four PDR keys above, pdr_calibration=scale_heading|--set pdr_step_rule=gait --set pdr_stride_k=0.57 --set pdr_heading=device_yaw --set pdr_use_gyroscope=true --set pdr_calibration=scale_heading"
  "canyon (all of the above)|--set profile=canyon"
)
# (the GNSS keys are each the paper's profile plus that key alone; the PDR keys accumulate, because
# the paper's literal 7.5 m/s² dip finds almost no step of a hand-held walk, so K and the heading
# change nothing without the gait rule)
datasets=(
  "sim-dense-urban|--log data/sim/dense-urban/gnss_log.txt --nav data/nagoya-septentrio-static/base.nav --truth data/sim/dense-urban/truth.csv"
  "sim-campus|--log data/sim/campus/gnss_log.txt --nav data/nagoya-septentrio-static/base.nav --truth data/sim/campus/truth.csv"
  "replay-dense-urban|--log $OUT/replay-dense-urban.txt --nav data/nagoya-septentrio-static/base.nav --truth data/sim/replay-dense-urban/truth.csv"
  "replay-campus|--log $OUT/replay-campus.txt --nav data/nagoya-septentrio-static/base.nav --truth data/sim/replay-campus/truth.csv"
  "pixel5|--obs $OUT/Pixel5_GnssLog.21o --nav data/gsdc-excerpts/rinex/nav/brdc1180.21n --truth data/gsdc2021-pixel5/ground_truth.csv"
  "berlin|--smartloc $OUT/berlin_input.txt --truth $OUT/berlin_gt.txt"
)
methods=(FGO FGO-CV FGO-CV-SMM FGO-PDR FGO-PDR-SMM FGO-PDR-CV FGO-PDR-CV-SMM EKF-PDR)
for ds in "${datasets[@]}"; do
  name=${ds%%|*}
  args=${ds#*|}
  echo
  echo "**$name**"
  echo
  header="| step |"
  rule="|---|"
  for m in "${methods[@]}"; do header+=" $m |"; rule+="---|"; done
  echo "$header"
  echo "$rule"
  i=0
  for st in "${steps[@]}"; do
    label=${st%%|*}
    extra=${st#*|}
    dir="$OUT/$name/$i"
    mkdir -p "$OUT/$name"
    # shellcheck disable=SC2086  # the argument lists are word lists
    "$CANYON" compare $args --out "$dir" --set profile=paper $extra > "$dir.log" 2>&1 ||
      { echo "canyon compare failed for $name / $label (see $dir.log)" >&2; exit 1; }
    row="| $label |"
    for m in "${methods[@]}"; do
      v=$(awk -F, -v m="$m" 'NR > 1 && $1 == m { print $2 }' "$dir/summary.csv")
      row+=" ${v:-—} |"
    done
    echo "$row"
    i=$((i + 1))
  done
  # the paper's own figure of merit: FGO-PDR-CV-SMM's RMSE improvement over FGO, in each profile
  gain() {
    awk -F, 'NR > 1 && $1 == "FGO" { f = $2 } NR > 1 && $1 == "FGO-PDR-CV-SMM" { p = $2 }
             END { if (f > 0 && p > 0) printf "%.1f %%", 100 * (f - p) / f; else printf "—" }' "$1/summary.csv"
  }
  echo
  echo "FGO-PDR-CV-SMM's RMSE improvement over FGO: paper profile $(gain "$OUT/$name/0"), canyon profile $(gain "$OUT/$name/$((i - 1))")"
done
