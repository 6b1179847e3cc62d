#!/usr/bin/env bash
# `canyon pdr` and `canyon simulate --replay-imu` end to end, and `canyon compare` on the bundled replay
# scenarios (data/sim/replay-*; their gnss_log.txt is bundled .xz). Usage: replay_test.sh CASE CANYON DATA_DIR OUT_DIR
set -uo pipefail
case_name=$1 canyon=$2 data=$3 out=$4
rm -rf "$out"; mkdir -p "$out"
fail() { echo "FAIL: $*"; exit 1; }
nav="$data/nagoya-septentrio-static/base.nav"
imu="$data/walk-imu-rtk/imu_1730.csv" pos="$data/walk-imu-rtk/gnss_1730_sf.pos"
# value of column COL for method M in summary.csv
metric() { awk -F, -v m="$2" -v c="$3" 'NR==1{for(i=1;i<=NF;i++) if($i==c) k=i} $1==m{print $k}' "$1/summary.csv"; }
le() { awk -v a="$1" -v b="$2" -v f="${3:-1}" 'BEGIN{exit !(a != "" && b != "" && a <= b*f)}'; }
# expect_error "what" "message part" command...: non-zero exit and the message on stderr
expect_error() {
  local what=$1 msg=$2; shift 2
  "$@" > "$out/err.out" 2> "$out/err.txt" && fail "$what: exited 0"
  grep -qF -- "$msg" "$out/err.txt" || fail "$what: message lacks '$msg': $(cat "$out/err.txt")"
}

case $case_name in
pdr_output)
  "$canyon" pdr --imu "$imu" --out "$out/steps.csv" > "$out/stdout.txt" 2> "$out/stderr.txt" || fail "pdr exited non-zero"
  cat "$out/stdout.txt"
  head -1 "$out/steps.csv" | grep -qx "t_s,gps_week,gps_tow,length_m,heading_deg,feature,stationary" \
    || fail "header differs: $(head -1 "$out/steps.csv")"
  n=$(sed -n 's/^steps \([0-9]*\) .*/\1/p' "$out/stdout.txt")
  rows=$(awk -F, 'NR>1 && $7==0' "$out/steps.csv" | wc -l)
  [ -n "$n" ] && [ "$n" -eq "$rows" ] || fail "printed $n steps, CSV has $rows accepted rows"
  [ "$n" -gt 100 ] || fail "only $n steps on a two-minute walk"
  # the printed distance is the sum of the accepted rows' lengths (1 mm each)
  d=$(sed -n 's/.* distance \([0-9.]*\) m.*/\1/p' "$out/stdout.txt")
  awk -F, -v d="$d" -v n="$n" 'NR>1{s+=$4} END{e=s-d; if(e<0)e=-e; exit !(e <= 0.0005*n + 0.005)}' "$out/steps.csv" \
    || fail "distance $d is not the sum of the lengths"
  awk -F, 'NR>1 && ($7!=0 && $7!=1)' "$out/steps.csv" | grep -q . && fail "stationary not 0/1"
  awk -F, 'NR>2 && $1 < prev {bad=1} NR>1{prev=$1} END{exit bad}' "$out/steps.csv" || fail "rows not in time order"
  grep -q "cadence" "$out/stdout.txt" || fail "no cadence"
  ;;
pdr_errors)
  cp "$imu" "$out/imu.csv"; sum=$(cksum < "$out/imu.csv")
  expect_error "missing --imu" "imu_missing.csv" "$canyon" pdr --imu "$out/imu_missing.csv" --out "$out/s.csv"
  expect_error "--out = --imu" "is the input --imu" "$canyon" pdr --imu "$out/imu.csv" --out "$out/imu.csv"
  [ "$(cksum < "$out/imu.csv")" = "$sum" ] || fail "the input was modified"
  expect_error "negative K" "--k '-0.5'" "$canyon" pdr --imu "$out/imu.csv" --out "$out/s.csv" --k -0.5
  expect_error "zero distance" "--calibrate-distance '0'" "$canyon" pdr --imu "$out/imu.csv" --out "$out/s.csv" --calibrate-distance 0
  expect_error "both inputs" "Exactly 1 option from [--imu,--log]" "$canyon" pdr --imu "$out/imu.csv" --log "$data/sim/campus/gnss_log.txt" --out "$out/s.csv"
  # a recording without gravity (accelerometer in the wrong unit) is refused, not turned into steps
  awk -F, 'NF==7{printf "%s,%s,%s,%s,%s,%s,%s\n",$1/100,$2/100,$3/100,$4,$5,$6,$7}' "$imu" > "$out/flat.csv"
  expect_error "no gravity" "gravity" "$canyon" pdr --imu "$out/flat.csv" --out "$out/s.csv"
  [ ! -e "$out/s.csv" ] || fail "an output was left by a refused run"
  ;;
replay_regenerates)
  # The bundled scenarios are what the command in their SOURCE.txt gives, byte for byte.
  for p in dense-urban campus; do
    seed=$(sed -n 's/^seed //p' "$data/sim/replay-$p/scenario.txt")
    rot=$(sed -n 's/^rotation_deg //p' "$data/sim/replay-$p/scenario.txt")
    "$canyon" simulate --replay-imu "$imu" --trajectory "$pos" --preset "$p" --nav "$nav" --seed "$seed" \
      --rotate-deg "$rot" --out "$out/$p" > "$out/$p.stdout" || fail "simulate --replay-imu $p"
    grep -q "IMU offset: trajectory time = IMU time + .* (estimated" "$out/$p.stdout" || fail "offset not printed"
    xz -dc "$data/sim/replay-$p/gnss_log.txt.xz" | cmp -s "$out/$p/gnss_log.txt" - || fail "$p/gnss_log.txt differs from the bundled file"
    for f in truth.csv ground_truth.csv buildings.txt scenario.txt; do
      cmp -s "$out/$p/$f" "$data/sim/replay-$p/$f" || fail "$p/$f differs from the bundled file"
    done
  done
  ;;
replay_compare_dense_urban|replay_compare_campus)
  p=${case_name#replay_compare_}; p=${p/_/-}
  dir="$data/sim/replay-$p"
  mkdir -p "$out/in"; xz -dc "$dir/gnss_log.txt.xz" > "$out/in/gnss_log.txt" || fail "cannot decompress $dir/gnss_log.txt.xz"
  "$canyon" compare --log "$out/in/gnss_log.txt" --nav "$nav" --truth "$dir/truth.csv" --out "$out" || fail "compare exited non-zero"
  cat "$out/summary.csv"
  epochs=$(($(wc -l < "$dir/truth.csv") - 1))
  # no magnetometer: the PDR headings are relative to the device; PDR and EKF-PDR, which would take them
  # as geographic directions, are refused (not run, with the reason); the FGO-PDR methods estimate the
  # heading offset in the graph
  for m in PDR EKF-PDR; do
    [ ! -e "$out/tracks/$m.csv" ] || fail "$m ran on device-relative headings"
    grep -q "^$m,,,," "$out/summary.csv" || fail "$m: expected an empty (not run) summary row"
  done
  [ -s "$out/pdr_calibration/FGO-PDR-CV-SMM.csv" ] || fail "no PDR calibration written for FGO-PDR-CV-SMM"
  for m in WLS FGO FGO-CV FGO-CV-SMM FGO-PDR FGO-PDR-SMM FGO-PDR-CV FGO-PDR-CV-SMM; do
    rows=$(($(wc -l < "$out/tracks/$m.csv") - 1))
    [ "$rows" -eq "$epochs" ] || fail "$m: $rows rows, expected one per epoch ($epochs)"
    r=$(metric "$out" $m rmse_m); [ -n "$r" ] || fail "$m: no rmse"
  done
  # the real IMU is used: the PDR-aided methods ran (an unusable IMU would leave them 'not run')
  a=$(metric "$out" FGO-PDR-CV-SMM availability); le 0.99 "$a" || fail "FGO-PDR-CV-SMM availability $a"
  fgo=$(metric "$out" FGO rmse_m); wls=$(metric "$out" WLS rmse_m)
  le "$fgo" "$wls" || fail "FGO rmse $fgo >= WLS $wls"
  [ -s "$out/report.html" ] || fail "no report.html"
  [ "$p" = campus ] || exit 0
  # The stride scale: the RTK path fits 0.96 (the pipeline's distance is 3.9 % long). The Doppler speed
  # holds the estimate where the positions shrink (docs/results.md, "Replay scenarios"): within 10 %
  # on the campus replay (the Doppler speed is within 4 % of the truth's there and the position fit,
  # which the open-sky control below puts 6 % low, still shares the estimate), and within 5 % in open sky.
  scale_median() { awk -F, 'NR==1{for(i=1;i<=NF;i++) c[$i]=i; next} {print $c["stride_scale"]}' "$1" | sort -g |
                   awk '{v[++n]=$1} END{if (n) print v[int((n+1)/2)]}'; }
  within() { awk -v a="$1" -v b="$2" -v f="$3" 'BEGIN{d=a-b; if(d<0)d=-d; exit !(a != "" && d <= f*b)}'; }
  s=$(scale_median "$out/pdr_calibration/FGO-PDR-CV-SMM.csv"); echo "campus replay: stride scale $s"
  within "$s" 0.96 0.10 || fail "campus replay: stride scale $s not within 10 % of 0.96"
  "$canyon" simulate --replay-imu "$imu" --trajectory "$pos" --preset open-sky --nav "$nav" --seed 11 --rotate-deg 0 \
    --out "$out/open" > /dev/null || fail "simulate open-sky"
  "$canyon" compare --log "$out/open/gnss_log.txt" --nav "$nav" --truth "$out/open/truth.csv" \
    --methods WLS,FGO-CV-SMM,FGO-PDR-CV-SMM --out "$out/open-cmp" > /dev/null || fail "compare open-sky"
  s=$(scale_median "$out/open-cmp/pdr_calibration/FGO-PDR-CV-SMM.csv"); echo "open-sky replay: stride scale $s"
  within "$s" 0.96 0.05 || fail "open-sky replay: stride scale $s not within 5 % of 0.96"
  # the shrinkage measurement: the open-sky GNSS track moves as the truth (along within 5 % of 1 at
  # every window, the Doppler speed within 2 %), the campus one covers less ground (30 s along < 0.9)
  shrink="$(dirname "$0")/../../scripts/track_shrinkage.py"
  python3 "$shrink" "$out/open/truth.csv" "open=$out/open-cmp/tracks/FGO-CV-SMM.csv" > "$out/open-shrink.txt" || fail "track_shrinkage.py"
  python3 "$shrink" "$dir/truth.csv" "campus=$out/tracks/FGO-CV-SMM.csv" > "$out/campus-shrink.txt" || fail "track_shrinkage.py"
  cat "$out/open-shrink.txt" "$out/campus-shrink.txt"
  [ "$(grep -c 'window' "$out/open-shrink.txt")" -eq 3 ] || fail "shrinkage: not three windows"
  awk '/window/ {d=$6-1; if(d<0)d=-d; if(d>0.05) bad=1} /velocity/ {d=$7-1; if(d<0)d=-d; if(d>0.02) bad=1} END{exit bad}' \
    "$out/open-shrink.txt" || fail "open-sky track measured as shrunk"
  awk '/window 30 s/ {f=1; if($6 >= 0.9) bad=1} END{exit bad || !f}' "$out/campus-shrink.txt" || fail "campus track not measured as shrunk"
  ;;
replay_inputs)
  # A GnssLogger log as the IMU and a truth CSV as the trajectory: replaying the bundled campus replay
  # along its own truth (same preset and start, offset 0) gives back its sensor rows: the values byte for
  # byte, the times to 1 us (the reader maps the boot clock to GPS time through whole milliseconds).
  mkdir -p "$out/in"; xz -dc "$data/sim/replay-campus/gnss_log.txt.xz" > "$out/in/gnss_log.txt"
  "$canyon" simulate --replay-imu "$out/in/gnss_log.txt" --trajectory "$data/sim/replay-campus/truth.csv" --preset campus \
    --nav "$nav" --seed 3 --imu-offset 0 --out "$out/again" > "$out/again.stdout" || fail "replay of a GnssLogger log"
  grep -q "IMU offset: trajectory time = IMU time + 0.000 s (given)" "$out/again.stdout" || fail "offset not printed as given"
  grep -E '^(Accel|Gyro),' "$out/in/gnss_log.txt" > "$out/a.txt"; grep -E '^(Accel|Gyro),' "$out/again/gnss_log.txt" > "$out/b.txt"
  [ -s "$out/a.txt" ] && cmp -s <(cut -d, -f1,2,4- "$out/a.txt") <(cut -d, -f1,2,4- "$out/b.txt") \
    || fail "the sensor rows differ from the input log's"
  paste -d, <(cut -d, -f3 "$out/a.txt") <(cut -d, -f3 "$out/b.txt") | awk -F, '{d=$1-$2; if(d<0)d=-d; if(d>1000) bad=1} END{exit bad}' \
    || fail "sensor times differ by more than 1 us"
  [ "$(grep -c '^Raw,' "$out/again/gnss_log.txt")" -gt 1000 ] || fail "few Raw rows"
  # the truth follows the given trajectory (same points, 1 Hz, same times)
  cmp -s <(cut -d, -f1 "$data/sim/replay-campus/truth.csv") <(cut -d, -f1 "$out/again/truth.csv") || fail "truth times differ"
  # a log without sensor rows has nothing for canyon pdr
  grep -v -E '^(Accel|Gyro),' "$out/in/gnss_log.txt" > "$out/noimu.txt"
  expect_error "no IMU rows" "no accelerometer samples" "$canyon" pdr --log "$out/noimu.txt" --out "$out/s.csv"
  ;;
replay_errors)
  expect_error "no trajectory" "--replay-imu and --trajectory go together" \
    "$canyon" simulate --replay-imu "$imu" --preset campus --nav "$nav" --out "$out/a"
  expect_error "duration" "--duration with --replay-imu" \
    "$canyon" simulate --replay-imu "$imu" --trajectory "$pos" --preset campus --nav "$nav" --out "$out/a" --duration 10
  expect_error "no overlap" "share less than one GNSS epoch interval" \
    "$canyon" simulate --replay-imu "$imu" --trajectory "$pos" --preset campus --nav "$nav" --out "$out/a" --imu-offset 0
  expect_error "bad offset" "--imu-offset 'soon'" \
    "$canyon" simulate --replay-imu "$imu" --trajectory "$pos" --preset campus --nav "$nav" --out "$out/a" --imu-offset soon
  # an output file of the directory that is an input
  mkdir -p "$out/b"; cp "$imu" "$out/b/gnss_log.txt"; sum=$(cksum < "$out/b/gnss_log.txt")
  expect_error "output = input" "--replay-imu" \
    "$canyon" simulate --replay-imu "$out/b/gnss_log.txt" --trajectory "$pos" --preset campus --nav "$nav" --out "$out/b"
  [ "$(cksum < "$out/b/gnss_log.txt")" = "$sum" ] || fail "the input was modified"
  head -2 "$pos" > "$out/one.pos"  # the column header and one point
  expect_error "short trajectory" "at least two points" \
    "$canyon" simulate --replay-imu "$imu" --trajectory "$out/one.pos" --preset campus --nav "$nav" --out "$out/c"
  ;;
*) fail "unknown case $case_name" ;;
esac
echo "PASS $case_name"
