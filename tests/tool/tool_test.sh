#!/usr/bin/env bash
# End-to-end checks of the canyon tool. Usage: tool_test.sh CASE CANYON DATA_DIR PIXEL5_OBS OUT_DIR
set -uo pipefail
case_name=$1 canyon=$2 data=$3 pixel5=$4 out=$5
rm -rf "$out"; mkdir -p "$out"
fail() { echo "FAIL: $*"; exit 1; }
# value of column COL for method M in summary.csv
metric() { awk -F, -v m="$2" -v c="$3" 'NR==1{for(i=1;i<=NF;i++) if($i==c) k=i} $1==m{print $k}' "$1/summary.csv"; }
# a <= b * f ?
le() { awk -v a="$1" -v b="$2" -v f="${3:-1}" 'BEGIN{exit !(a != "" && b != "" && a <= b*f)}'; }
# lo <= v <= hi ?
in_band() { awk -v v="$1" -v lo="$2" -v hi="$3" 'BEGIN{exit !(v != "" && v >= lo && v <= hi)}'; }
numeric() { [[ $1 =~ ^-?[0-9]+(\.[0-9]+)?$ ]]; }

case $case_name in
paper_findings_dense_urban|paper_findings_campus)
  scen=${case_name#paper_findings_}; scen=${scen/_/-}
  "$canyon" compare --log "$data/sim/$scen/gnss_log.txt" --nav "$data/nagoya-septentrio-static/base.nav" \
    --truth "$data/sim/$scen/truth.csv" --out "$out" || fail "compare exited non-zero"
  cat "$out/summary.csv"
  fgo=$(metric "$out" FGO rmse_m); wls=$(metric "$out" WLS rmse_m); full=$(metric "$out" FGO-PDR-CV-SMM rmse_m)
  ekf=$(metric "$out" EKF-PDR rmse_m); pcv=$(metric "$out" FGO-PDR-CV rmse_m)
  # The paper's qualitative findings (issue acceptance): FGO-PDR-CV-SMM at most 0.7 x FGO; FGO below WLS.
  le "$full" "$fgo" 0.7 || fail "FGO-PDR-CV-SMM rmse $full > 0.7 x FGO $fgo"
  le "$fgo" "$wls" || fail "FGO rmse $fgo >= WLS $wls"
  if [ "$scen" = dense-urban ]; then
    le "$pcv" "$ekf" || fail "EKF-PDR ($ekf) is not worse than FGO-PDR-CV ($pcv) in the dense-urban case"
  fi
  for m in WLS PDR FGO EKF-PDR FGO-CV FGO-CV-SMM FGO-PDR FGO-PDR-SMM FGO-PDR-CV FGO-PDR-CV-SMM; do
    [ -s "$out/tracks/$m.csv" ] || fail "missing track $m"
    rows=$(($(wc -l < "$out/tracks/$m.csv") - 1))
    [ "$rows" -eq 301 ] || fail "$m: $rows rows, expected one per epoch (301)"
  done
  [ -s "$out/report.html" ] || fail "no report.html"
  # the percentile, vertical and consistency columns: numeric for every method that ran
  for c in p50_m p95_m gsdc_score_m rmse_up_m mean_up_m max_up_m within_1sigma_ellipse within_2sigma_ellipse \
           within_sigma_h within_sigma_up; do
    for m in WLS FGO EKF-PDR FGO-CV-SMM FGO-PDR-CV-SMM; do
      v=$(metric "$out" $m $c); numeric "$v" || fail "$m: $c '$v' is not a number"
    done
  done
  awk -F, 'NR==1{for(i=1;i<=NF;i++)c[$i]=i; next}
           $c["status"] != "no_solution" { for (k in want) if ($c[k] !~ /^-?[0-9]+(\.[0-9]+)?$/) { print k "=" $c[k]; exit 1 } }
           BEGIN{split("sigma_up_m error_h_m error_e_m error_n_m error_up_m", w, " "); for (i in w) want[w[i]]=1}' \
    "$out/tracks/FGO-CV-SMM.csv" || fail "track columns sigma_up_m/error_*_m not numeric"
  # error_h_m is hypot(error_e_m, error_n_m)
  awk -F, 'NR==1{for(i=1;i<=NF;i++)c[$i]=i; next} $c["error_h_m"] != "" {
             d = $c["error_h_m"] - sqrt($c["error_e_m"]^2 + $c["error_n_m"]^2); if (d > 0.002 || d < -0.002) exit 1 }' \
    "$out/tracks/FGO-CV-SMM.csv" || fail "error_h_m differs from hypot(error_e_m, error_n_m)"
  # Honest covariances (the default covariance=correlated, docs/methods.md "Reported covariances"): a
  # 2-D Gaussian error lies inside its 1-sigma ellipse at 39.3 % of the epochs. 301 epochs give a
  # binomial sigma of 2.8 points; the errors are correlated in time (NLOS along the same buildings),
  # which leaves fewer independent epochs, so the band is 39 +/- 8 points (about 3 sigma). On campus
  # (where covariance_correlation_max_lag_s was set) the 1-sigma fraction is in the band; the 2-sigma
  # fraction stays below 86.5 % because the errors have a bias and heavier tails than a Gaussian
  # (docs/results.md), so only >= 70 % is asserted. In the dense-urban street the east bias of the
  # NLOS-dominated fixes exceeds what the residuals show: the covariances stay optimistic there and the
  # test asserts only that they are several times less so than the raw marginals.
  "$canyon" compare --log "$data/sim/$scen/gnss_log.txt" --nav "$data/nagoya-septentrio-static/base.nav" \
    --truth "$data/sim/$scen/truth.csv" --out "$out/raw" --methods FGO-CV-SMM --set covariance=raw > /dev/null ||
    fail "compare --set covariance=raw"
  raw=$(metric "$out/raw" FGO-CV-SMM within_1sigma_ellipse); def=$(metric "$out" FGO-CV-SMM within_1sigma_ellipse)
  if [ "$scen" = campus ]; then
    for m in FGO-CV-SMM FGO-PDR-CV-SMM; do
      f1=$(metric "$out" $m within_1sigma_ellipse); f2=$(metric "$out" $m within_2sigma_ellipse)
      in_band "$f1" 0.31 0.47 || fail "$m: $f1 of the epochs inside the 1-sigma ellipse, expected 0.39 +/- 0.08"
      in_band "$f2" 0.70 0.94 || fail "$m: $f2 of the epochs inside the 2-sigma ellipse, expected 0.70 .. 0.94"
    done
    le "$raw" "$def" 0.8 || fail "raw marginals ($raw inside 1 sigma) not clearly below the scaled ones ($def)"
  else
    le "$raw" "$def" 0.33 || fail "raw marginals ($raw inside 1 sigma) not several times below the scaled ones ($def)"
  fi
  ;;
pixel5_real_drive)
  [ -f "$pixel5" ] || fail "decompressed Pixel 5 RINEX missing: $pixel5"
  "$canyon" compare --obs "$pixel5" --nav "$data/gsdc-excerpts/rinex/nav/brdc1180.21n" \
    --truth "$data/gsdc2021-pixel5/ground_truth.csv" --out "$out" || fail "compare exited non-zero"
  cat "$out/summary.csv"
  wls=$(metric "$out" WLS rmse_m); wlsmax=$(metric "$out" WLS max_m)
  for m in FGO FGO-CV; do
    r=$(metric "$out" $m rmse_m); x=$(metric "$out" $m max_m); a=$(metric "$out" $m availability)
    le "$r" "$wls" || fail "$m rmse $r does not beat WLS $wls"
    le "$x" "$wlsmax" || fail "$m max $x does not beat WLS max $wlsmax"
  done
  # every epoch of the drive has usable measurements: the motion factors give a solution everywhere
  a=$(metric "$out" FGO-CV availability); le 1 "$a" || fail "FGO-CV availability $a < 1"
  ;;
pixel5_tdcp)
  # Time-differenced carrier phase (docs/tdcp.md) on the Pixel 5 drive: measured RMSE 4.36 m against
  # FGO-CV-SMM's 4.82 m (ratio 0.90); the bound asks for a real improvement (ratio <= 0.97) with room
  # for numerical noise. tdcp=off gives FGO-CV-SMM's graph: the same row.
  [ -f "$pixel5" ] || fail "decompressed Pixel 5 RINEX missing: $pixel5"
  nav="$data/gsdc-excerpts/rinex/nav/brdc1180.21n" truth="$data/gsdc2021-pixel5/ground_truth.csv"
  "$canyon" compare --obs "$pixel5" --nav "$nav" --truth "$truth" --methods FGO-CV-SMM,FGO-TDCP-CV-SMM \
    --out "$out/on" || fail "compare exited non-zero"
  cat "$out/on/summary.csv"
  base=$(metric "$out/on" FGO-CV-SMM rmse_m); tdcp=$(metric "$out/on" FGO-TDCP-CV-SMM rmse_m)
  le "$tdcp" "$base" 0.97 || fail "FGO-TDCP-CV-SMM rmse $tdcp is not below 0.97 x FGO-CV-SMM's $base"
  le "$(metric "$out/on" FGO-TDCP-CV-SMM p95_m)" "$(metric "$out/on" FGO-CV-SMM p95_m)" || fail "TDCP worsens P95"
  a=$(metric "$out/on" FGO-TDCP-CV-SMM availability); le 1 "$a" || fail "FGO-TDCP-CV-SMM availability $a < 1"
  "$canyon" compare --obs "$pixel5" --nav "$nav" --truth "$truth" --methods FGO-TDCP-CV-SMM --set tdcp=off \
    --out "$out/off" || fail "compare tdcp=off exited non-zero"
  [ "$(metric "$out/off" FGO-TDCP-CV-SMM rmse_m)" = "$base" ] || fail "tdcp=off is not FGO-CV-SMM"
  # the Pixel 5 graph has ~40 000 factors: threads=3 assembles it on three threads, the same solution
  # up to the order of the additions (far below the three written decimals)
  "$canyon" compare --obs "$pixel5" --nav "$nav" --truth "$truth" --methods FGO-CV-SMM --set threads=3 \
    --out "$out/threads" || fail "compare threads=3 exited non-zero"
  [ "$(metric "$out/threads" FGO-CV-SMM rmse_m)" = "$base" ] || fail "threads=3 changes FGO-CV-SMM's RMSE"
  "$canyon" run --method FGO-TDCP-CV-SMM --obs "$pixel5" --nav "$nav" --out "$out/t.csv" --verbose 2> "$out/run.txt" \
    || fail "run exited non-zero"
  grep -Eq "^[1-9][0-9]{3,} TDCP factors; carrier links: continuous [0-9]+" "$out/run.txt" || fail "no TDCP factor count"
  # streamed (each carrier link joins two consecutive epochs, judged from those two alone): measured
  # smoothed RMSE 4.34 m against FGO-CV-SMM's 4.81 m (0.90), filtered 4.30 m against 5.00 m (0.86);
  # the bound is 0.97 for both
  truth_rmse() { sed -n "s/^truth $2: rmse_m=\([0-9.]*\).*/\1/p" "$1"; }
  for m in FGO-TDCP-CV-SMM FGO-CV-SMM; do
    "$canyon" run --method $m --obs "$pixel5" --nav "$nav" --stream --truth "$truth" --out "$out/s.csv" \
      > "$out/stream-$m.txt" 2>&1 || { cat "$out/stream-$m.txt"; fail "--stream $m failed"; }
    grep "^truth" "$out/stream-$m.txt"
  done
  for kind in smoothed filtered; do
    s1=$(truth_rmse "$out/stream-FGO-TDCP-CV-SMM.txt" $kind); s0=$(truth_rmse "$out/stream-FGO-CV-SMM.txt" $kind)
    le "$s1" "$s0" 0.97 || fail "streamed FGO-TDCP-CV-SMM $kind rmse '$s1' is not below 0.97 x FGO-CV-SMM's '$s0'"
  done
  # the dual-frequency ionosphere is fitted over a window reaching into later epochs: batch only
  "$canyon" run --method FGO-CV-SMM --obs "$pixel5" --nav "$nav" --stream --set ionosphere=dual_frequency \
    --out "$out/s.csv" 2> "$out/stream_iono.txt" && fail "--stream accepted ionosphere=dual_frequency"
  grep -q "ionosphere=klobuchar" "$out/stream_iono.txt" || fail "the --stream refusal does not name the key"
  # A static receiver (Nagoya, Septentrio, 1 Hz): with TDCP, plain FGO's epoch-to-epoch displacement
  # is mm (measured 3.5 mm RMS against 60 mm without); the bound is 2 cm.
  xz -dc "$data/nagoya-septentrio-static/rover.obs.xz" > "$out/rover.obs" || fail "xz"
  "$canyon" run --method FGO --obs "$out/rover.obs" --nav "$data/nagoya-septentrio-static/base.nav" --set tdcp=on \
    --out "$out/static.csv" || fail "static run exited non-zero"
  step=$(awk -F, 'NR==1{for(i=1;i<=NF;i++){if($i=="x_m")x=i;if($i=="y_m")y=i;if($i=="z_m")z=i};next}
                  $x!=""{if(n++){d=($x-px)^2+($y-py)^2+($z-pz)^2;s+=d;k++} px=$x;py=$y;pz=$z}
                  END{if(k) printf "%.4f", sqrt(s/k)}' "$out/static.csv")
  echo "static epoch-to-epoch displacement RMS: $step m"
  le "$step" 0.02 || fail "static receiver moves $step m RMS between epochs with TDCP"
  ;;
run_outputs)
  log="$data/sim/dense-urban/gnss_log.txt" nav="$data/nagoya-septentrio-static/base.nav"
  "$canyon" run --method FGO-PDR-CV-SMM --log "$log" --nav "$nav" --out "$out/t.csv" || fail "run csv"
  head -1 "$out/t.csv" | grep -qx "gps_week,gps_tow,unix_ms,lat_deg,lon_deg,height_m,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps,sigma_h_m,num_sats,status,sigma_up_m" \
    || fail "CSV header differs: $(head -1 "$out/t.csv")"
  [ $(($(wc -l < "$out/t.csv") - 1)) -eq 301 ] || fail "not one row per epoch"
  for f in pos kml geojson; do
    "$canyon" run --method FGO --log "$log" --nav "$nav" --out "$out/t.$f" --format $f || fail "run --format $f"
    [ -s "$out/t.$f" ] || fail "empty $f"
  done
  grep -q "^%  GPST" "$out/t.pos" || fail "pos header"
  [ $(grep -vc "^%" "$out/t.pos") -eq 301 ] || fail "pos rows"
  grep -q "<coordinates>" "$out/t.kml" || fail "kml"
  grep -q '"LineString"' "$out/t.geojson" || fail "geojson"
  echo '{"kernel": "huber:1.5", "cv_sigma_mps": 0.3}' > "$out/cfg.json"
  "$canyon" run --method FGO-CV --log "$log" --nav "$nav" --config "$out/cfg.json" --set smm_sigma_mps2=0.2 \
    --out "$out/c.csv" || fail "config file and --set"
  ;;
pdr_calibration)
  log="$data/sim/dense-urban/gnss_log.txt" nav="$data/nagoya-septentrio-static/base.nav"
  hdr="gps_week,tow_begin_s,tow_end_s,epochs,stride_scale,stride_scale_sigma,heading_offset_deg,heading_offset_sigma_deg"
  # run: the calibration beside the track (default pdr_calibration=scale_heading), none: no file
  "$canyon" run --method FGO-PDR-CV-SMM --log "$log" --nav "$nav" --out "$out/t.csv" || fail "run"
  [ "$(head -1 "$out/t.csv.pdr_calibration.csv")" = "$hdr" ] || fail "calibration header: $(head -1 "$out/t.csv.pdr_calibration.csv")"
  # 300 s in 30 s blocks. The simulated walker's steps follow Weinberg with the simulator's k = 0.713
  # (sim/settings.hpp) and the pipeline measures them with its default K = 0.57: the true stride scale
  # is 0.713 / 0.57 = 1.251; the estimate must be within 5 % of it (a block's σ is ~2 %, the pipeline's
  # own bias on the simulated bounce ~3 %), and the magnetometer's heading offset within 10 degrees of 0
  [ $(($(wc -l < "$out/t.csv.pdr_calibration.csv") - 1)) -eq 10 ] || fail "not one row per 30 s block"
  awk -F, 'NR>1 && ($5 < 1.19 || $5 > 1.31 || $7 < -10 || $7 > 10 || $6 == "" || $8 == "") {bad=1} END{exit bad}' \
    "$out/t.csv.pdr_calibration.csv" || fail "calibration far from the simulated K ratio: $(cat "$out/t.csv.pdr_calibration.csv")"
  "$canyon" run --method FGO-PDR-CV-SMM --log "$log" --nav "$nav" --out "$out/n.csv" --set pdr_calibration=none || fail "run none"
  [ ! -e "$out/n.csv.pdr_calibration.csv" ] || fail "a calibration file without calibration"
  # compare: one file per FGO-PDR method in pdr_calibration/, drawn in the report
  "$canyon" compare --log "$log" --nav "$nav" --truth "$data/sim/dense-urban/truth.csv" --out "$out/cmp" \
    --methods FGO,FGO-PDR,FGO-PDR-CV-SMM || fail "compare"
  for m in FGO-PDR FGO-PDR-CV-SMM; do [ -s "$out/cmp/pdr_calibration/$m.csv" ] || fail "no pdr_calibration/$m.csv"; done
  [ ! -e "$out/cmp/pdr_calibration/FGO.csv" ] || fail "a calibration file for FGO"
  grep -q 'id="pdr-calibration"' "$out/cmp/report.html" || fail "no calibration panel in the report"
  # Without a magnetometer the headings are relative to the device: only the heading offset may use them
  grep -v "^UncalMag" "$log" > "$out/nomag.txt"
  if "$canyon" run --method FGO-PDR --log "$out/nomag.txt" --nav "$nav" --out "$out/d.csv" --set pdr_calibration=none \
    2> "$out/d.err"; then fail "device-relative headings accepted with pdr_calibration=none"; fi
  grep -q "relative to the device.*pdr_calibration=scale_heading" "$out/d.err" || fail "message: $(cat "$out/d.err")"
  [ ! -e "$out/d.csv" ] || fail "an output file was left for a refused run"
  if "$canyon" run --method EKF-PDR --log "$out/nomag.txt" --nav "$nav" --out "$out/e.csv" 2> "$out/e.err"; then
    fail "EKF-PDR took device-relative headings as geographic"; fi
  grep -q "relative to the device" "$out/e.err" || fail "EKF-PDR message: $(cat "$out/e.err")"
  "$canyon" run --method FGO-PDR-CV-SMM --log "$out/nomag.txt" --nav "$nav" --out "$out/c.csv" \
    --truth "$data/sim/dense-urban/truth.csv" > "$out/c.txt" || fail "calibrated run without magnetometer"
  cat "$out/c.txt" "$out/c.csv.pdr_calibration.csv"
  "$canyon" compare --log "$out/nomag.txt" --nav "$nav" --truth "$data/sim/dense-urban/truth.csv" --out "$out/cmpd" \
    > "$out/cmpd.txt" || fail "compare without magnetometer"
  grep -q "^EKF-PDR *not run: .*relative to the device" "$out/cmpd.txt" || fail "compare: $(cat "$out/cmpd.txt")"
  grep -q "^PDR *not run: .*relative to the device" "$out/cmpd.txt" || fail "compare: $(cat "$out/cmpd.txt")"
  cat "$out/cmpd.txt"
  # compare where every method asked for is refused: one error with each method's reason
  if "$canyon" compare --log "$out/nomag.txt" --nav "$nav" --truth "$data/sim/dense-urban/truth.csv" \
       --out "$out/cmpn" --methods EKF-PDR,FGO-PDR --set pdr_calibration=none 2> "$out/cmpn.err"; then
    fail "compare with every method refused exited 0"; fi
  grep -q "none of the methods asked for can run" "$out/cmpn.err" || fail "compare message: $(cat "$out/cmpn.err")"
  grep -q "FGO-PDR: not run: .*relative to the device" "$out/cmpn.err" || fail "compare reason: $(cat "$out/cmpn.err")"
  ;;
compare_no_truth)
  # `canyon compare` without --truth: availability, residual statistics and the distance between methods.
  # (a) a real GnssLogger log without IMU: the PDR methods are listed once as not run, with the reason.
  "$canyon" compare --log "$data/google-demo-logs/pseudoranges_log_2016_08_22_14_45_50.txt" \
    --nav "$data/google-demo-logs/hour2350.16n" --out "$out/real" > "$out/real.txt" || fail "compare without truth exited non-zero"
  cat "$out/real.txt"
  grep -q "^no ground truth: " "$out/real.txt" || fail "the console table does not say what it shows"
  s="$out/real/summary.csv"
  head -1 "$s" | grep -q "^method,rmse_m,mean_m,std_m,max_m,availability,improvement_rmse_pct,epochs_suspect," \
    || fail "summary.csv does not begin with the error columns: $(head -1 "$s")"
  for c in epochs epochs_ok epochs_motion_only epochs_no_solution frac_ok frac_motion_only frac_suspect frac_no_solution \
           pr_rms_m pr_p50_abs_m pr_p95_abs_m doppler_rms_mps doppler_p50_abs_mps doppler_p95_abs_mps diff_reference \
           diff_epochs diff_rms_m diff_p50_m diff_p95_m note; do
    head -1 "$s" | tr ',' '\n' | grep -qx "$c" || fail "summary.csv lacks column $c"
  done
  num() { awk -v v="$1" 'BEGIN{exit !(v ~ /^-?[0-9]+(\.[0-9]+)?$/)}'; }
  for m in WLS FGO FGO-CV FGO-CV-SMM; do
    [ -z "$(metric "$out/real" $m rmse_m)" ] || fail "$m: rmse_m not blank without truth"
    for c in frac_ok frac_no_solution pr_rms_m pr_p50_abs_m pr_p95_abs_m epochs; do
      v=$(metric "$out/real" $m $c); num "$v" || fail "$m $c '$v' is not a number"
    done
    f=$(metric "$out/real" $m frac_ok); le "$f" 1 || fail "$m frac_ok $f > 1"
    [ "$(metric "$out/real" $m epochs)" -eq 207 ] || fail "$m: epochs $(metric "$out/real" $m epochs), expected 207"
  done
  for m in WLS FGO FGO-CV; do
    [ "$(metric "$out/real" $m diff_reference)" = FGO-CV-SMM ] || fail "$m: distances not from FGO-CV-SMM"
    v=$(metric "$out/real" $m diff_rms_m); num "$v" || fail "$m diff_rms_m '$v' is not a number"
  done
  [ -z "$(metric "$out/real" FGO-CV-SMM diff_reference)" ] || fail "the reference has a distance from itself"
  v=$(metric "$out/real" FGO doppler_rms_mps); num "$v" || fail "FGO doppler_rms_mps '$v' is not a number"
  for m in PDR EKF-PDR FGO-PDR FGO-PDR-CV-SMM; do
    [ "$(metric "$out/real" $m note)" = "not run: no IMU data" ] || fail "$m: note '$(metric "$out/real" $m note)'"
    grep -q "^$m .*not run: no IMU data" "$out/real.txt" || fail "$m: not listed as not run on the console"
  done
  [ ! -e "$out/real/truth.csv" ] || fail "truth.csv written without truth"
  [ -s "$out/real/report.html" ] || fail "no report.html"
  grep -q 'id="no-truth-note"' "$out/real/report.html" || fail "the report does not say it has no truth"
  grep -q 'id="chart-diff"' "$out/real/report.html" || fail "the report has no inter-method distance panel"
  sat="$out/real/satellites.csv"
  head -1 "$sat" | grep -qx "gps_week,gps_tow,sat,elevation_deg,azimuth_deg,cn0_dbhz,used,nlos" || fail "satellites.csv header: $(head -1 "$sat")"
  awk -F, 'NR>1 && !($1 ~ /^[0-9]+$/ && $2 ~ /^[0-9.]+$/ && $3 ~ /^[GRECJ][0-9][0-9]$/ && ($7=="0"||$7=="1") && $8=="") {bad++}
           NR>1 && $4 ~ /^-?[0-9.]+$/ && $6 ~ /^[0-9.]+$/ {good++}
           END{exit !(bad==0 && good>1000)}' "$sat" || fail "satellites.csv rows are not as expected"
  r="$out/real/residuals/FGO.csv"
  head -1 "$r" | grep -qx "kind,value,gps_tow,sat" || fail "residual header: $(head -1 "$r")"
  awk -F, 'NR>1 && !(($1=="pseudorange_m"||$1=="doppler_mps") && $2 ~ /^-?[0-9.]+$/ && $3 ~ /^[0-9.]+$/ && $4 ~ /^[GRECJ][0-9][0-9]$/) {bad++}
           NR>1 {n++} END{exit !(bad==0 && n>500)}' "$r" || fail "residuals/FGO.csv rows without time or satellite"
  # (b) a simulated scenario (its signals.csv beside the log): nlos is 0/1 and some signals are NLOS
  "$canyon" simulate --preset campus --nav "$data/nagoya-septentrio-static/base.nav" --out "$out/sim" --duration 30 \
    > /dev/null || fail "simulate"
  "$canyon" compare --log "$out/sim/gnss_log.txt" --nav "$data/nagoya-septentrio-static/base.nav" --out "$out/simcmp" \
    --methods WLS,FGO,FGO-PDR > "$out/sim.txt" || fail "compare on the simulated log exited non-zero"
  awk -F, 'NR>1 && !($8=="0"||$8=="1") {bad++} NR>1 && $8=="1" {nlos++} END{exit !(bad==0 && nlos>0)}' \
    "$out/simcmp/satellites.csv" || fail "satellites.csv of a simulated scenario lacks LOS/NLOS"
  [ "$(metric "$out/simcmp" FGO diff_reference)" = WLS ] || fail "without FGO-CV-SMM the reference is not the first method"
  ;;
bad_input)
  log="$data/sim/dense-urban/gnss_log.txt" nav="$data/nagoya-septentrio-static/base.nav"
  expect_error() {  # expect_error PATTERN OUTFILE ARGS...
    local pat=$1 o=$2; shift 2
    local msg; msg=$("$canyon" "$@" 2>&1); local rc=$?
    [ $rc -ne 0 ] || fail "exit 0 for: $*"
    echo "$msg" | grep -q -- "$pat" || fail "message for '$*' lacks '$pat': $msg"
    [ ! -e "$o" ] || fail "an output file was left for a failed run: $o"
    echo "ok: $pat"
  }
  expect_error "unknown method 'FGO-XYZ'" "$out/a.csv" run --method FGO-XYZ --log "$log" --nav "$nav" --out "$out/a.csv"
  expect_error "needs IMU data" "$out/b.csv" run --method FGO-PDR --obs "$data/rtklib-testdata/07590920.05o" \
    --nav "$data/rtklib-testdata/07590920.05n" --out "$out/b.csv"
  expect_error "do not cover the observation period" "$out/c.csv" run --method FGO --log "$log" \
    --nav "$data/gsdc-excerpts/rinex/nav/brdc1180.21n" --out "$out/c.csv"
  expect_error "unknown configuration key 'no_such_key'" "$out/d.csv" run --method FGO --log "$log" --nav "$nav" \
    --set no_such_key=1 --out "$out/d.csv"
  : > "$out/empty.txt"
  expect_error "no observation epochs" "$out/e.csv" run --method FGO --log "$out/empty.txt" --nav "$nav" --out "$out/e.csv"
  ;;
*) fail "unknown case $case_name" ;;
esac
echo "PASS: $case_name"
