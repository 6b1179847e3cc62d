#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Degenerate inputs end to end through `canyon run` (docs/reliability.md, "Degenerate inputs").
# Inputs: the first minute of data/sim/campus/gnss_log.txt with one small transformation each (awk).
# Every run must write one CSV row per input epoch with a status (ok, motion_only, suspect or
# no_solution), no ok/motion_only row without a position, and print the warning the user must read.
# Usage: degenerate_tool.sh CASE CANYON DATA_DIR OUT_DIR [PIXEL5_RINEX]
# (time_shift: the decompressed GSDC Pixel 5 RINEX, tests/CMakeLists.txt)
set -uo pipefail
case_name=$1 canyon=$2 data=$3 out=$4 pixel5=${5:-}
rm -rf "$out"; mkdir -p "$out"
fail() { echo "FAIL: $*"; exit 1; }
nav="$data/nagoya-septentrio-static/base.nav"
t0=12345000000000  # TimeNanos of the campus log's first epoch
s0=12340000000000  # elapsedRealtimeNanos of the sensor rows at that time (another clock)
all="WLS PDR FGO EKF-PDR FGO-CV FGO-CV-SMM FGO-PDR FGO-PDR-SMM FGO-PDR-CV FGO-PDR-CV-SMM"

# excerpt SECONDS > file: the header and the records of the first SECONDS
excerpt() { awk -F, -v t0=$t0 -v s0=$s0 -v s="$1" '/^#/{print;next} {if ($3 < ($1=="Raw" ? t0 : s0) + (s + 0.5) * 1e9) print}' "$data/sim/campus/gnss_log.txt"; }
# run METHOD LOG OUT [ARGS...]: canyon run, stderr kept in OUT.err; returns canyon's exit code
run() { local m=$1 log=$2 o=$3; shift 3; "$canyon" run --method "$m" --log "$log" --nav "$nav" --out "$o" "$@" 2> "$o.err"; }
# rows CSV: data rows; status CSV N: rows with status N; check_rows CSV EXPECTED
rows() { echo $(($(wc -l < "$1") - 1)); }
status() { awk -F, -v s="$2" 'NR>1 && $15==s' "$1" | wc -l; }
check_rows() {
  [ -s "$1" ] || fail "$1 not written: $(cat "$1.err" 2>/dev/null)"
  [ "$(rows "$1")" -eq "$2" ] || fail "$1: $(rows "$1") rows, expected one per input epoch ($2)"
  bad=$(awk -F, 'NR>1 && ($15=="ok" || $15=="motion_only") && ($7=="" || $7=="nan" || $8=="" || $9=="")' "$1" | wc -l)
  [ "$bad" -eq 0 ] || fail "$1: $bad ok/motion_only rows without a position"
  nostat=$(awk -F, 'NR>1 && $15!="ok" && $15!="motion_only" && $15!="no_solution" && $15!="suspect"' "$1" | wc -l)
  [ "$nostat" -eq 0 ] || fail "$1: $nostat rows without a status"
}
# all_methods LOG EPOCHS: every method writes one row per epoch
all_methods() {
  for m in $all; do
    run $m "$1" "$out/$m.csv" || fail "$m exited non-zero on $1: $(cat "$out/$m.csv.err")"
    check_rows "$out/$m.csv" "$2"
  done
}
expect_msg() { grep -qF -- "$2" "$1" || fail "$1 lacks '$2': $(cat "$1")"; echo "ok: $2"; }

case $case_name in
few_satellites)
  excerpt 60 > "$out/base.txt"
  for k in 0 2; do
    # epochs 20-29 keep k usable records (the others: State 0, no code lock)
    awk -F, -v OFS=, -v t0=$t0 -v k=$k '$1=="Raw"{e=int(($3-t0)/1e9+0.5); if($3!=last){n=0;last=$3} n++; if(e>=20&&e<30&&n>k) $14=0} {print}' \
      "$out/base.txt" > "$out/k$k.txt"
    all_methods "$out/k$k.txt" 61
    [ "$(status "$out/WLS.csv" no_solution)" -eq 10 ] || fail "k=$k: WLS should report no fix at the 10 epochs"
    [ "$(status "$out/FGO.csv" no_solution)" -eq 10 ] || fail "k=$k: FGO should report no_solution at the 10 epochs"
    for m in FGO-CV FGO-PDR FGO-PDR-CV-SMM EKF-PDR; do
      [ "$(status "$out/$m.csv" no_solution)" -eq 0 ] || fail "k=$k: $m lost epochs"
    done
    if [ $k -eq 0 ]; then
      for m in FGO-CV FGO-PDR FGO-PDR-CV-SMM; do
        [ "$(status "$out/$m.csv" motion_only)" -eq 10 ] || fail "k=0: $m should carry the 10 epochs motion_only"
      done
    fi
  done
  ;;
clock_reset)
  excerpt 60 > "$out/base.txt"
  # from epoch 30: receiver clock estimate +50 us (15 km of clock bias), HardwareClockDiscontinuityCount 1
  awk -F, -v OFS=, -v t0=$t0 '$1=="Raw"{if(($3-t0)/1e9>=29.5){$7=sprintf("%.9f",$7-50000); $11=1}} {print}' "$out/base.txt" > "$out/reset.txt"
  all_methods "$out/reset.txt" 61
  expect_msg "$out/FGO.csv.err" "receiver clock restart"
  for m in FGO FGO-PDR-CV-SMM EKF-PDR; do
    run $m "$out/base.txt" "$out/base_$m.csv" || fail "$m on the unmodified excerpt"
    # the track does not notice the reset: < 1 m from the one without it (the jump pulled it 14-21 km off)
    d=$(paste -d, "$out/base_$m.csv" "$out/$m.csv" | awk -F, 'NR>1{o=NF/2; d=sqrt(($7-$(7+o))^2+($8-$(8+o))^2+($9-$(9+o))^2); if(d>mx)mx=d} END{print mx+0}')
    awk -v d="$d" 'BEGIN{exit !(d < 1.0)}' || fail "$m: the clock reset moved the track by $d m"
  done
  ;;
gaps_duplicates_order)
  excerpt 150 > "$out/base.txt"
  # gaps: epochs 20-24 (5 s) and 40-99 (a minute) missing
  awk -F, -v t0=$t0 '$1=="Raw"{e=int(($3-t0)/1e9+0.5); if((e>=20&&e<25)||(e>=40&&e<100)) next} {print}' "$out/base.txt" > "$out/gap.txt"
  all_methods "$out/gap.txt" 86
  # the rows are the input epochs: the minute gap stays a gap (tow jumps 61 s between rows 35 and 36)
  jump=$(awk -F, 'NR==36{a=$2} NR==37{print $2-a}' "$out/FGO-PDR.csv")
  [ "$jump" = 61 ] || fail "rows around the minute gap are $jump s apart, expected 61"
  # duplicates: epochs 10-14 written twice, epoch 20 repeated after 21, epochs 30 and 31 swapped
  excerpt 60 > "$out/b60.txt"
  awk -F, -v t0=$t0 '$1=="Raw"{e=int(($3-t0)/1e9+0.5); if(e>=10&&e<15) print; if(e==20) b20=b20 $0 "\n"; if(e==22&&b20!=""){printf "%s", b20; b20=""}
       if(e==30){b30=b30 $0 "\n"; next} if(e==32&&b30!=""){printf "%s", b30; b30=""}} {print}' "$out/b60.txt" > "$out/dup.txt"
  all_methods "$out/dup.txt" 61
  expect_msg "$out/FGO.csv.err" "1 epoch(s) out of time order, sorted"
  expect_msg "$out/FGO.csv.err" "1 repeated epoch(s) merged"
  expect_msg "$out/FGO.csv.err" "repeated measurement(s) of the same satellite and signal dropped"
  run WLS "$out/b60.txt" "$out/b60_WLS.csv" || fail "WLS on the clean excerpt"
  cmp -s <(cut -d, -f1-9 "$out/b60_WLS.csv") <(cut -d, -f1-9 "$out/WLS.csv") || fail "sorted and merged log differs from the clean one"
  ;;
cut_and_absurd)
  excerpt 60 > "$out/base.txt"
  # cut in the middle of the last line (no newline at the end)
  n=$(wc -c < "$out/base.txt"); last=$(tail -1 "$out/base.txt" | wc -c)
  head -c $((n - last / 2)) "$out/base.txt" > "$out/cut.txt"
  lines=$(($(wc -l < "$out/cut.txt") + 1))
  all_methods "$out/cut.txt" 61
  expect_msg "$out/FGO.csv.err" "1 malformed row(s) skipped; first: $out/cut.txt:$lines"
  expect_msg "$out/FGO.csv.err" "truncated line?"
  # absurd values in epochs 10-19: C/N0 1e9, Doppler NaN, received SV time +0.1 s (negative range),
  # C/N0 -5, pseudorange rate 1e7 m/s
  awk -F, -v OFS=, -v t0=$t0 '$1=="Raw"{e=int(($3-t0)/1e9+0.5); if($3!=last){n=0;last=$3} n++;
       if(e>=10&&e<20){ if(n==1)$17="1e9"; if(n==2)$18="NaN"; if(n==3)$15=sprintf("%.0f",$15+1e8); if(n==4)$17="-5"; if(n==5)$18="1e7"}} {print}' \
    "$out/base.txt" > "$out/absurd.txt"
  all_methods "$out/absurd.txt" 61
  expect_msg "$out/FGO.csv.err" "10 pseudorange(s) outside the plausible range rejected"
  expect_msg "$out/FGO.csv.err" "30 measurement value(s) physically impossible"
  [ "$(status "$out/WLS.csv" ok)" -eq 61 ] || fail "absurd values cost WLS fixes"
  ;;
nav_coverage)
  excerpt 30 > "$out/base.txt"
  other="$data/google-demo-logs/hour1820.16n"
  # nothing covered: a clear error naming both files and both time ranges, non-zero exit, no output
  if "$canyon" run --method FGO --log "$out/base.txt" --nav "$other" --out "$out/none.csv" 2> "$out/none.err"; then
    fail "exit 0 although no epoch has an ephemeris"
  fi
  [ ! -e "$out/none.csv" ] || fail "an output file was left for a failed run"
  expect_msg "$out/none.err" "hour1820.16n: ephemerides from 2016-06-30T"
  expect_msg "$out/none.err" "do not cover the observation period ($out/base.txt: 2024-06-24T08:20:00 GPST to 2024-06-24T08:20:30 GPST)"
  # partly covered: a 2016 recording followed by the 2024 walk, base.nav only: warning, status per epoch
  cat "$data/google-demo-logs/pseudoranges_log_2016_06_30_21_26_07.txt" "$out/base.txt" > "$out/mixed.txt"
  for m in WLS FGO FGO-PDR-CV-SMM EKF-PDR; do
    run $m "$out/mixed.txt" "$out/$m.csv" || fail "$m exited non-zero on a partly covered log: $(cat "$out/$m.csv.err")"
    check_rows "$out/$m.csv" $((223 + 31))
    [ "$(status "$out/$m.csv" no_solution)" -eq 223 ] || fail "$m: the 223 uncovered epochs should be no_solution"
  done
  expect_msg "$out/FGO.csv.err" "do not cover 223 of the 254 epochs of $out/mixed.txt"
  ;;
imu_clock)
  excerpt 60 > "$out/base.txt"
  grep -v "^UncalAccel\|^UncalMag" "$out/base.txt" > "$out/gnss_only.txt"
  # the accelerometer as a plain CSV, once in GPS seconds (the format's origin), once on the boot clock
  awk -F, 'BEGIN{print "t_s,ax_mps2,ay_mps2,az_mps2"} $1=="UncalAccel"{printf "%.3f,%s,%s,%s\n", $2/1000-315964800+18, $4, $5, $6}' \
    "$out/base.txt" > "$out/imu_gps.csv"
  awk -F, 'BEGIN{print "t_s,ax_mps2,ay_mps2,az_mps2"} $1=="UncalAccel"{printf "%.3f,%s,%s,%s\n", $3/1e9, $4, $5, $6}' \
    "$out/base.txt" > "$out/imu_boot.csv"
  run FGO-PDR "$out/gnss_only.txt" "$out/gps.csv" --imu "$out/imu_gps.csv" || fail "FGO-PDR with a GPS-time IMU: $(cat "$out/gps.csv.err")"
  check_rows "$out/gps.csv" 61
  ! grep -q "uncovered" "$out/gps.csv.err" || fail "GPS-time IMU reported uncovered: $(cat "$out/gps.csv.err")"
  [ -s "$out/gps.csv.pdr_calibration.csv" ] || fail "no heading offset estimated for the accelerometer-only IMU"
  # accelerometer only: the headings are relative to the device, never geographic without the offset
  if run FGO-PDR "$out/gnss_only.txt" "$out/none.csv" --imu "$out/imu_gps.csv" --set pdr_calibration=none; then
    fail "FGO-PDR took device-relative headings as geographic (pdr_calibration=none)"; fi
  expect_msg "$out/none.csv.err" "the PDR headings are relative to the device (no magnetometer)"
  expect_msg "$out/none.csv.err" "--set pdr_calibration=scale_heading"
  if run EKF-PDR "$out/gnss_only.txt" "$out/ekf.csv" --imu "$out/imu_gps.csv"; then
    fail "EKF-PDR took device-relative headings as geographic"; fi
  expect_msg "$out/ekf.csv.err" "EKF-PDR would take them as geographic directions"
  if run FGO-PDR "$out/gnss_only.txt" "$out/boot.csv" --imu "$out/imu_boot.csv"; then fail "FGO-PDR accepted an IMU on another clock"; fi
  [ ! -e "$out/boot.csv" ] || fail "an output file was left for a failed run"
  expect_msg "$out/boot.csv.err" "leave 60 of the 60 GNSS epoch intervals"
  expect_msg "$out/boot.csv.err" "timestamps on another clock"
  # an IMU gap (accelerometer missing 20-40 s): warning, PDR factors absent there, every epoch solved
  awk -F, -v s0=$s0 '$1=="UncalAccel"{t=($3-s0)/1e9; if(t>20&&t<40) next} {print}' "$out/base.txt" > "$out/imu_gap.txt"
  all_methods "$out/imu_gap.txt" 61
  expect_msg "$out/FGO-PDR.csv.err" "leave 20 of the 60 GNSS epoch intervals"
  [ "$(status "$out/FGO-PDR.csv" no_solution)" -eq 0 ] || fail "FGO-PDR lost epochs in the IMU gap"
  ;;
integrity_config)
  excerpt 30 > "$out/base.txt"
  # refused MESSAGE ARGS...: a configuration value out of range stops the run, naming the key and range
  refused() {
    local msg=$1; shift
    if "$canyon" run --method FGO --log "$out/base.txt" --nav "$nav" --out "$out/r.csv" "$@" 2> "$out/r.err"; then
      fail "accepted $*"
    fi
    [ ! -e "$out/r.csv" ] || fail "an output file was left for $*"
    expect_msg "$out/r.err" "$msg"
  }
  refused "configuration key 'max_iterations': bad value '0': out of range (expected an integer >= 1)" --set max_iterations=0
  refused "configuration key 'cv_sigma_mps': bad value '0': out of range (expected a finite number > 0)" --set cv_sigma_mps=0
  refused "configuration key 'kernel': bad value 'cauchy:-1'" --set kernel=cauchy:-1
  refused "configuration key 'elevation_mask_deg': bad value '200': out of range (expected a finite number in [0, 90])" \
    --set elevation_mask_deg=200
  refused "configuration key 'relative_cost_tolerance': bad value '-1'" --set relative_cost_tolerance=-1
  printf '{"cv_sigma_mps": 0.4, "cv_sigma_mps": 0.6}\n' > "$out/dup.json"
  refused "dup.json: configuration key 'cv_sigma_mps' is given more than once" --config "$out/dup.json"
  # .pos quality flag: ok -> 5 (single), motion_only -> 7 (dead reckoning): epochs 20-29 without satellites
  excerpt 60 > "$out/b60.txt"
  awk -F, -v OFS=, -v t0=$t0 '$1=="Raw"{e=int(($3-t0)/1e9+0.5); if(e>=20&&e<30) $14=0} {print}' "$out/b60.txt" > "$out/k0.txt"
  run FGO-PDR "$out/k0.txt" "$out/k0.pos" --format pos || fail "FGO-PDR --format pos: $(cat "$out/k0.pos.err")"
  q7=$(awk '!/^%/ && $6==7' "$out/k0.pos" | wc -l); q5=$(awk '!/^%/ && $6==5' "$out/k0.pos" | wc -l)
  [ "$q7" -eq 10 ] && [ "$q5" -eq 51 ] || fail "Q flags: $q5 rows Q=5 (expected 51), $q7 rows Q=7 (expected 10)"
  expect_msg "$out/k0.pos" "7:dr,0:suspect"
  ;;
time_shift)
  [ -f "$pixel5" ] || fail "decompressed Pixel 5 RINEX missing: '$pixel5'"
  navp="$data/gsdc-excerpts/rinex/nav/brdc1180.21n"
  # the first 120 epochs of the drive with every time tag one hour late (22:19 -> 23:19, same day)
  awk '/^>/{n++; if(n>120) exit; $0=substr($0,1,13) sprintf("%02d", substr($0,14,2)+1) substr($0,16)} {print}' \
    "$pixel5" > "$out/shift.21o"
  for m in WLS FGO-CV; do
    "$canyon" run --method $m --obs "$out/shift.21o" --nav "$navp" --out "$out/$m.csv" 2> "$out/$m.csv.err" ||
      fail "$m exited non-zero on the shifted drive: $(cat "$out/$m.csv.err")"
    check_rows "$out/$m.csv" 120
    # no ok or motion_only row off the ground (height_m, column 6) or faster than 100 m/s
    bad=$(awk -F, 'NR>1 && ($15=="ok" || $15=="motion_only") && ($6 < -500 || $6 > 9000 || $10^2+$11^2+$12^2 > 1e4)' \
      "$out/$m.csv" | wc -l)
    [ "$bad" -eq 0 ] || fail "$m: $bad ok/motion_only rows off the ground or too fast"
  done
  # measured: WLS 74 suspect (the other 46 no_solution), FGO-CV all 120 (955 km up, 800 m/s before)
  [ "$(status "$out/WLS.csv" suspect)" -ge 70 ] || fail "WLS: $(status "$out/WLS.csv" suspect) suspect rows, expected >= 70"
  [ "$(status "$out/FGO-CV.csv" suspect)" -eq 120 ] || fail "FGO-CV: $(status "$out/FGO-CV.csv" suspect) suspect rows, expected 120"
  # .pos: the suspect rows are still written, with Q = 0
  "$canyon" run --method FGO-CV --obs "$out/shift.21o" --nav "$navp" --out "$out/FGO-CV.pos" --format pos 2> /dev/null ||
    fail "FGO-CV --format pos on the shifted drive"
  q0=$(awk '!/^%/ && $6==0' "$out/FGO-CV.pos" | wc -l)
  [ "$q0" -eq 120 ] || fail "FGO-CV .pos: $q0 rows with Q=0, expected the 120 suspect ones"
  # the user is told once per track, with the count
  expect_msg "$out/FGO-CV.csv.err" "FGO-CV: 120 of 120 positioned epochs suspect"
  [ "$(grep -c "suspect" "$out/FGO-CV.csv.err")" -eq 1 ] || fail "FGO-CV: the suspect warning should come once: $(cat "$out/FGO-CV.csv.err")"
  echo "ok: WLS $(status "$out/WLS.csv" suspect) and FGO-CV $(status "$out/FGO-CV.csv" suspect) of 120 rows suspect"
  ;;
reader_integrity)
  excerpt 60 > "$out/base.txt"
  # FullBiasNanos NaN in every Raw row of epochs 20-29: those epochs keep their rows (no measurement
  # can be formed without the epoch's own bias), and availability counts them
  awk -F, -v OFS=, -v t0=$t0 '$1=="Raw"{e=int(($3-t0)/1e9+0.5); if(e>=20&&e<30) $6="NaN"} {print}' "$out/base.txt" > "$out/nobias.txt"
  for m in WLS FGO-CV; do
    run $m "$out/nobias.txt" "$out/nobias_$m.csv" || fail "$m on NaN FullBiasNanos: $(cat "$out/nobias_$m.csv.err")"
    check_rows "$out/nobias_$m.csv" 61
  done
  [ "$(status "$out/nobias_WLS.csv" no_solution)" -eq 10 ] || fail "WLS: the 10 epochs without a bias should be no_solution"
  [ "$(status "$out/nobias_FGO-CV.csv" motion_only)" -eq 10 ] || fail "FGO-CV: the 10 epochs without a bias should be motion_only"
  expect_msg "$out/nobias_WLS.csv.err" "10 Raw epoch(s) without FullBiasNanos kept without measurements"
  "$canyon" compare --log "$out/nobias.txt" --nav "$nav" --truth "$data/sim/campus/truth.csv" --methods WLS --out "$out/cmp" \
    > /dev/null 2>&1 || fail "compare on NaN FullBiasNanos"
  a=$(awk -F, '$1=="WLS"{print $6}' "$out/cmp/summary.csv")
  awk -v a="$a" 'BEGIN{exit !(a > 0.83 && a < 0.84)}' || fail "WLS availability $a, expected 51/61 = 0.836"
  # NaN C/N0 in 12 Raw rows: counted, never taken as a strong signal
  awk -F, -v OFS=, '$1=="Raw"{n++; if(n%50==0 && k<12){$17="NaN"; k++}} {print}' "$out/base.txt" > "$out/nocn0.txt"
  run WLS "$out/nocn0.txt" "$out/nocn0.csv" || fail "WLS on NaN C/N0: $(cat "$out/nocn0.csv.err")"
  check_rows "$out/nocn0.csv" 61
  expect_msg "$out/nocn0.csv.err" "12 measurement(s) without a finite Cn0DbHz"
  # unknown ConstellationType (0, 9) and Svid 0: counted
  awk -F, -v OFS=, '$1=="Raw"{n++; if(n==100) $29=0; if(n==200) $29=9; if(n==300) $12=0} {print}' "$out/base.txt" > "$out/badsys.txt"
  run WLS "$out/badsys.txt" "$out/badsys.csv" || fail "WLS on unknown constellations: $(cat "$out/badsys.csv.err")"
  check_rows "$out/badsys.csv" 61
  expect_msg "$out/badsys.csv.err" "2 Raw row(s) of an unknown ConstellationType and 1 of an invalid Svid not used"
  if [ -f "$pixel5" ]; then
    navp="$data/gsdc-excerpts/rinex/nav/brdc1180.21n"
    # a RINEX file cut inside its 21st epoch (the first satellite line of it kept): the 20 complete epochs
    awk '/^>/{n++} n==21{if(++k>2) exit} {print}' "$pixel5" > "$out/cut.21o"
    run_obs() { "$canyon" run --method "$1" --obs "$2" --nav "$3" --out "$4" 2> "$4.err"; }
    run_obs WLS "$out/cut.21o" "$navp" "$out/cut.csv" || fail "WLS on a cut RINEX: $(cat "$out/cut.csv.err")"
    check_rows "$out/cut.csv" 20
    expect_msg "$out/cut.csv.err" "file ends inside the epoch at line"
    # a NaN pseudorange in the first epoch: counted with its line
    awk '/^>/{n++} n==1 && /^G/ && !d{$0=substr($0,1,3) sprintf("%14s", "NaN") substr($0,18); d=1} {print}' "$out/cut.21o" > "$out/nan.21o"
    run_obs WLS "$out/nan.21o" "$navp" "$out/nan.csv" || fail "WLS on a NaN pseudorange: $(cat "$out/nan.csv.err")"
    check_rows "$out/nan.csv" 20
    expect_msg "$out/nan.csv.err" "values that are not finite numbers, not used; pseudoranges 1 (first at line"
    # navigation data: TGD (broadcast orbit 6, third value) NaN in the first record is an error
    # naming file, line, satellite and field; a file cut inside its header or its last record
    awk 'h{n++; if(n==7) $0=substr($0,1,41) sprintf("%19s", "NaN") substr($0,61)} /END OF HEADER/{h=1} {print}' "$navp" > "$out/tgd.21n"
    if run_obs WLS "$out/cut.21o" "$out/tgd.21n" "$out/tgd.csv"; then fail "a NaN TGD was accepted"; fi
    expect_msg "$out/tgd.csv.err" "tgd.21n:"
    expect_msg "$out/tgd.csv.err" "is not finite: 'NaN'"
    grep -q "G[0-9][0-9]" "$out/tgd.csv.err" || fail "the NaN TGD message names no satellite: $(cat "$out/tgd.csv.err")"
    head -n 5 "$navp" > "$out/header_cut.21n"
    if run_obs WLS "$out/cut.21o" "$out/header_cut.21n" "$out/hc.csv"; then fail "a nav file cut in its header was accepted"; fi
    expect_msg "$out/hc.csv.err" "file ends inside the header (no END OF HEADER)"
    head -n -3 "$navp" > "$out/record_cut.21n"
    run_obs WLS "$out/cut.21o" "$out/record_cut.21n" "$out/rc.csv" || fail "WLS with a nav file cut in its last record: $(cat "$out/rc.csv.err")"
    check_rows "$out/rc.csv" 20
    expect_msg "$out/rc.csv.err" "file ends inside the record at line"
  fi
  ;;
imu_plausibility)
  excerpt 60 > "$out/base.txt"
  grep -v "^UncalAccel\|^UncalMag" "$out/base.txt" > "$out/gnss_only.txt"
  # an accelerometer that reads all zeros (no gravity): no PDR is possible
  awk -F, 'BEGIN{print "t_s,ax_mps2,ay_mps2,az_mps2"} $1=="UncalAccel"{printf "%.3f,0,0,0\n", $2/1000-315964800+18}' \
    "$out/base.txt" > "$out/imu_zero.csv"
  if run FGO-PDR "$out/gnss_only.txt" "$out/zero.csv" --imu "$out/imu_zero.csv"; then fail "FGO-PDR accepted an all-zero IMU"; fi
  [ ! -e "$out/zero.csv" ] || fail "an output file was left for a failed run"
  expect_msg "$out/zero.csv.err" "accelerometer refused (no PDR possible): median |a| 0 m/s^2"
  # a method without PDR runs, and says the IMU was not used
  run FGO-CV "$out/gnss_only.txt" "$out/zero_cv.csv" --imu "$out/imu_zero.csv" || fail "FGO-CV with an all-zero IMU: $(cat "$out/zero_cv.csv.err")"
  check_rows "$out/zero_cv.csv" 61
  expect_msg "$out/zero_cv.csv.err" "accelerometer refused (no PDR)"
  # compare: the PDR methods are listed as not run, never solved with a stand-still PDR
  "$canyon" compare --log "$out/gnss_only.txt" --nav "$nav" --imu "$out/imu_zero.csv" --truth "$data/sim/campus/truth.csv" \
    --methods FGO-CV,FGO-PDR --out "$out/cmp" > "$out/cmp.out" 2> "$out/cmp.err" || fail "compare: $(cat "$out/cmp.err")"
  grep -q "FGO-PDR .*not run: no IMU data" "$out/cmp.out" || fail "compare ran FGO-PDR on a refused IMU: $(cat "$out/cmp.out")"
  [ ! -e "$out/cmp/tracks/FGO-PDR.csv" ] || fail "compare wrote a FGO-PDR track from a refused IMU"
  # one absurd sample (1e30) is dropped and counted; the PDR still runs
  awk -F, 'BEGIN{print "t_s,ax_mps2,ay_mps2,az_mps2"} $1=="UncalAccel"{n++; printf "%.3f,%s,%s,%s\n", $2/1000-315964800+18, (n==500 ? "1e30" : $4), $5, $6}' \
    "$out/base.txt" > "$out/imu_spike.csv"
  run FGO-PDR "$out/gnss_only.txt" "$out/spike.csv" --imu "$out/imu_spike.csv" || fail "FGO-PDR with one absurd sample: $(cat "$out/spike.csv.err")"
  check_rows "$out/spike.csv" 61
  expect_msg "$out/spike.csv.err" "accelerometer: 1 of"
  ;;
*) fail "unknown case $case_name" ;;
esac
echo "PASS: $case_name"
