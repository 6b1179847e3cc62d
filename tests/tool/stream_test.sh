#!/usr/bin/env bash
# End-to-end checks of `canyon run --stream`. Usage: stream_test.sh CASE CANYON DATA_DIR PIXEL5_OBS OUT_DIR
set -uo pipefail
case_name=$1 canyon=$2 data=$3 pixel5=$4 out=$5
rm -rf "$out"; mkdir -p "$out"
fail() { echo "FAIL: $*"; exit 1; }
nav_sim="$data/nagoya-septentrio-static/base.nav"
du="$data/sim/dense-urban"
# horizontal RMSE of a solution CSV against a truth CSV (gps_time_s,lat_deg,lon_deg,...), epochs
# matched by GPS time; spherical Earth for the metre conversion (< 0.5 % of the error).
rmse_h() {
  awk -F, 'NR==FNR { if (FNR > 1) { la[sprintf("%.1f", $1)] = $2; lo[sprintf("%.1f", $1)] = $3 } next }
           FNR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
           { k = sprintf("%.1f", $(c["gps_week"]) * 604800 + $(c["gps_tow"]));
             if (!(k in la) || $(c["lat_deg"]) == "") next;
             r = 6371000; d2r = 3.14159265358979 / 180;
             dn = ($(c["lat_deg"]) - la[k]) * d2r * r; de = ($(c["lon_deg"]) - lo[k]) * d2r * r * cos(la[k] * d2r);
             s += dn * dn + de * de; n++ }
           END { if (n == 0) print ""; else printf "%.4f\n", sqrt(s / n) }' "$1" "$2"
}
le() { awk -v a="$1" -v b="$2" -v f="${3:-1}" 'BEGIN{exit !(a != "" && b != "" && a <= b*f)}'; }
# largest difference to batch LM printed by --check-batch
batch_diff() { sed -n 's/^batch check: max position difference to batch LM of the same graph \([0-9.]*\) m.*/\1/p' "$1"; }

case $case_name in
dense_urban_incremental)
  # The incremental smoother's final track against batch LM of the same graph, from the same initial
  # values. Huber: with the default Cauchy kernel (non-convex) the two reach different local minima
  # (4.4 cm apart on this scenario, docs/smoothers.md), so equality is a property of a convex kernel.
  "$canyon" run --method FGO-PDR-CV-SMM --log "$du/gnss_log.txt" --nav "$nav_sim" --stream --smoother incremental \
    --set kernel=huber:1.345 --filtered-out "$out/filtered.csv" --out "$out/smoothed.csv" --check-batch \
    --truth "$du/truth.csv" > "$out/stdout.txt" 2> "$out/stderr.txt" || { cat "$out/stderr.txt"; fail "run --stream exited non-zero"; }
  cat "$out/stdout.txt"
  grep -Eq '^update_us median=[0-9.]+ p95=[0-9.]+ max=[0-9.]+' "$out/stdout.txt" || fail "no update_us line"
  d=$(batch_diff "$out/stdout.txt")
  le "$d" 0.01 || fail "incremental vs batch LM: $d m > 1 cm"
  for f in filtered smoothed; do
    [ "$(head -1 "$out/$f.csv")" = "gps_week,gps_tow,unix_ms,lat_deg,lon_deg,height_m,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps,sigma_h_m,num_sats,status,sigma_up_m" ] ||
      fail "$f.csv: unexpected header"
    rows=$(($(wc -l < "$out/$f.csv") - 1))
    [ "$rows" -eq 301 ] || fail "$f.csv: $rows rows, expected one per epoch (301)"
  done
  # smoothing helps: the smoothed track is no worse than the filtered one
  fr=$(rmse_h "$du/truth.csv" "$out/filtered.csv"); sr=$(rmse_h "$du/truth.csv" "$out/smoothed.csv")
  echo "filtered rmse $fr m, smoothed rmse $sr m"
  le "$sr" "$fr" || fail "smoothed rmse $sr > filtered $fr"
  # --truth: the tool's own statistics agree with this script's (spherical Earth here: < 0.5 %)
  for f in filtered smoothed; do
    t=$(sed -n "s/^truth $f: rmse_m=\([0-9.]*\) .*/\1/p" "$out/stdout.txt")
    mine=$([ $f = filtered ] && echo "$fr" || echo "$sr")
    awk -v a="$t" -v b="$mine" 'BEGIN { exit !(a != "" && (a - b) ^ 2 <= (0.01 * b) ^ 2) }' ||
      fail "--truth $f rmse '$t' differs from the CSV's $mine by more than 1 %"
  done
  # one Gauss-Newton pass per update and doubled thresholds: still one row per epoch, accuracy comparable
  "$canyon" run --method FGO-PDR-CV-SMM --log "$du/gnss_log.txt" --nav "$nav_sim" --stream --smoother-iterations 1 \
    --relin-scale 2 --out "$out/fast.csv" > "$out/fast.txt" 2> /dev/null || fail "--smoother-iterations 1 --relin-scale 2 failed"
  rows=$(($(wc -l < "$out/fast.csv") - 1))
  [ "$rows" -eq 301 ] || fail "fast.csv: $rows rows, expected 301"
  fa=$(rmse_h "$du/truth.csv" "$out/fast.csv")
  echo "1 iteration, thresholds x2: smoothed rmse $fa m"
  le "$fa" "$sr" 1.1 || fail "1 iteration and doubled thresholds: smoothed rmse $fa > 1.1 x $sr"
  # --truth without --stream: the batch track's statistics, checked the same way
  "$canyon" run --method FGO-PDR-CV-SMM --log "$du/gnss_log.txt" --nav "$nav_sim" --truth "$du/truth.csv" \
    --out "$out/batch.csv" > "$out/batch.txt" 2> /dev/null || fail "run --truth (batch) failed"
  t=$(sed -n 's/^truth FGO-PDR-CV-SMM: rmse_m=\([0-9.]*\) .*/\1/p' "$out/batch.txt")
  br=$(rmse_h "$du/truth.csv" "$out/batch.csv")
  awk -v a="$t" -v b="$br" 'BEGIN { exit !(a != "" && (a - b) ^ 2 <= (0.01 * b) ^ 2) }' ||
    fail "run --truth rmse '$t' differs from the CSV's $br by more than 1 %"
  ;;
dense_urban_fixed_lag)
  # A short window (5 s) against the EKF baseline on the same scenario: no worse (issue acceptance).
  "$canyon" run --method FGO-PDR-CV-SMM --log "$du/gnss_log.txt" --nav "$nav_sim" --stream --smoother fixed-lag --lag 5 \
    --filtered-out "$out/filtered.csv" --out "$out/smoothed.csv" > "$out/stdout.txt" 2> "$out/stderr.txt" ||
    { cat "$out/stderr.txt"; fail "run --stream fixed-lag exited non-zero"; }
  cat "$out/stdout.txt"
  "$canyon" run --method EKF-PDR --log "$du/gnss_log.txt" --nav "$nav_sim" --out "$out/ekf.csv" 2> /dev/null ||
    fail "EKF-PDR exited non-zero"
  fr=$(rmse_h "$du/truth.csv" "$out/filtered.csv"); sr=$(rmse_h "$du/truth.csv" "$out/smoothed.csv")
  er=$(rmse_h "$du/truth.csv" "$out/ekf.csv")
  echo "fixed-lag 5 s: filtered rmse $fr m, smoothed rmse $sr m; EKF-PDR rmse $er m"
  le "$fr" "$er" || fail "fixed-lag filtered rmse $fr > EKF-PDR $er"
  le "$sr" "$er" || fail "fixed-lag smoothed rmse $sr > EKF-PDR $er"
  # a window longer than the scenario is the incremental smoother: same smoothed track, with the
  # same thresholds (the fixed-lag smoother's are half the incremental one's; with different ones
  # the default kernel's non-convex cost can end in another optimum, 10 cm away)
  "$canyon" run --method FGO-PDR-CV-SMM --log "$du/gnss_log.txt" --nav "$nav_sim" --stream --smoother fixed-lag --lag 1000 \
    --out "$out/long.csv" > /dev/null 2>&1 || fail "fixed-lag 1000 s exited non-zero"
  "$canyon" run --method FGO-PDR-CV-SMM --log "$du/gnss_log.txt" --nav "$nav_sim" --stream --relin-scale 0.5 \
    --out "$out/inc.csv" > /dev/null 2>&1 || fail "incremental exited non-zero"
  worst=$(paste -d, "$out/long.csv" "$out/inc.csv" | awk -F, 'NR > 1 && $7 != "" { o = NF / 2; d = sqrt(($7-$(7+o))^2 + ($8-$(8+o))^2 + ($9-$(9+o))^2); if (d > m) m = d } END { printf "%.4f\n", m }')
  echo "fixed-lag (1000 s) vs incremental: max position difference $worst m"
  le "$worst" 0.01 || fail "long-window fixed-lag differs from incremental by $worst m"
  # A window of 200 s (of the 300): at the end its estimates match the whole-graph optimum (the
  # incremental smoother, which equals batch LM of the same graph to 0.6 mm: dense_urban_incremental)
  # within 1 cm. Huber, whose optimum is unique; the paper's fixed PDR factor (pdr_calibration=none),
  # the graph whose only non-linearity is the range. Shorter windows do not (100 s: 1.5 cm, 150 s:
  # 2.8 cm at the window's old edge): the epochs that left them still move by up to 1.7 m / 1.1 m in
  # the whole-graph solution, and their factors were frozen into the prior where they were then.
  # lag200 SETTINGS... LIMIT: the window's largest difference to the whole-graph optimum
  lag200() {
    local tag=$1 limit=$2; shift 2
    "$canyon" run --method FGO-PDR-CV-SMM --log "$du/gnss_log.txt" --nav "$nav_sim" --stream --smoother fixed-lag --lag 200 \
      --set kernel=huber:1.345 "$@" --out "$out/lag200$tag.csv" > /dev/null 2>&1 || fail "fixed-lag 200 s exited non-zero"
    "$canyon" run --method FGO-PDR-CV-SMM --log "$du/gnss_log.txt" --nav "$nav_sim" --stream --set kernel=huber:1.345 \
      "$@" --out "$out/inc_huber$tag.csv" > /dev/null 2>&1 || fail "incremental (Huber) exited non-zero"
    rows=$(wc -l < "$out/inc_huber$tag.csv")
    [ "$rows" -eq 302 ] || fail "expected 301 epochs and a header, got $rows lines"
    worst=$(paste -d, "$out/lag200$tag.csv" "$out/inc_huber$tag.csv" | awk -F, -v n="$rows" \
      'NR > n - 200 && $7 != "" { o = NF / 2; d = sqrt(($7-$(7+o))^2 + ($8-$(8+o))^2 + ($9-$(9+o))^2); c++; if (d > m) m = d }
       END { if (c < 190) m = 99; printf "%.4f\n", m }')
    echo "fixed-lag (200 s) vs the whole-graph optimum over the window ($*): max position difference $worst m"
    le "$worst" "$limit" || fail "fixed-lag 200 s window ($*) differs from the whole-graph optimum by $worst m"
  }
  lag200 _none 0.01 --set pdr_calibration=none
  # With the PDR calibration the heading offset's rotation is a second non-linearity with a long lever:
  # an epoch that left froze it at the offset estimated then, and the error of that linearisation is
  # |D| Δψ² / 2 for the displacement D its calibration block spans across the window (~100 m) and the
  # change of the offset since (~0.05 rad, 1-2 σ of a block): ~0.1-0.3 m.
  lag200 _cal 0.3
  ;;
pixel5_incremental)
  [ -f "$pixel5" ] || fail "decompressed Pixel 5 RINEX missing: $pixel5"
  # the batch comparison is left to the normal build under the sanitizers (CANYON_SANITIZED, set by
  # tests/tool/CMakeLists.txt): it is most of the test's time there
  check=--check-batch
  [ -n "${CANYON_SANITIZED:-}" ] && check=""
  # shellcheck disable=SC2086
  "$canyon" run --method FGO-CV --obs "$pixel5" --nav "$data/gsdc-excerpts/rinex/nav/brdc1180.21n" --stream \
    --set kernel=huber:1.345 --out "$out/smoothed.csv" $check > "$out/stdout.txt" 2> "$out/stderr.txt" ||
    { cat "$out/stderr.txt"; fail "run --stream exited non-zero"; }
  cat "$out/stdout.txt"
  rows=$(($(wc -l < "$out/smoothed.csv") - 1))
  [ "$rows" -eq 1985 ] || fail "smoothed.csv: $rows rows, expected one per epoch (1985)"
  if [ -n "$check" ]; then
    d=$(batch_diff "$out/stdout.txt")
    le "$d" 0.01 || fail "incremental vs batch LM on the Pixel 5 drive: $d m > 1 cm"
  fi
  ;;
bad_input)
  # refused WHAT MESSAGE RUN-ARGS...: `canyon run` with these arguments must fail, saying MESSAGE
  n=0
  refused() {
    local what=$1 message=$2
    shift 2
    n=$((n + 1))
    "$canyon" run "$@" --out "$out/x.csv" 2> "$out/e$n.txt" && fail "$what accepted"
    grep -q -- "$message" "$out/e$n.txt" || fail "unclear message for $what: $(cat "$out/e$n.txt")"
  }
  sim=(--log "$du/gnss_log.txt" --nav "$nav_sim")
  refused "--stream with WLS" "factor-graph methods" --method WLS "${sim[@]}" --stream
  refused "an unknown smoother" "unknown smoother 'bayes-tree'" --method FGO "${sim[@]}" --stream --smoother bayes-tree
  refused "--filtered-out without --stream" "need --stream" --method FGO "${sim[@]}" --filtered-out "$out/f.csv"
  refused "--smoother-iterations 0" "smoother-iterations must be >= 1" --method FGO "${sim[@]}" --stream \
    --smoother-iterations 0
  refused "--relin-scale -1" "relin-scale must be a positive number" --method FGO "${sim[@]}" --stream --relin-scale -1
  refused "--smoother-iterations without --stream" "need --stream" --method FGO "${sim[@]}" --smoother-iterations 1
  refused "--relin-skip -2" "relin-skip must be >= 1" --method FGO "${sim[@]}" --stream --relin-skip -2
  refused "--relin-skip without --stream" "need --stream" --method FGO "${sim[@]}" --relin-skip 5
  refused "--truth covering no epoch" "covers none of the" --method FGO "${sim[@]}" \
    --truth "$data/gsdc2021-pixel5/ground_truth.csv"
  [ ! -e "$out/x.csv" ] || fail "an output file was written by a failed run"
  ;;
*) fail "unknown case $case_name" ;;
esac
echo "PASS $case_name"
