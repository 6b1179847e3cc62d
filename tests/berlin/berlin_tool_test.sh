#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# End-to-end check of `canyon compare --smartloc` on the bundled smartLoc Berlin Potsdamer Platz drive
# (1372 epochs, GPS + GLONASS, a car in a dense urban canyon; no IMU).
#   berlin_tool_test.sh CANYON INPUT.txt GT.txt OUT_DIR
# Asserts on this drive: FGO and FGO-CV beat WLS in horizontal RMSE and MAX,
# with a solution at every epoch (every epoch of the drive has usable pseudoranges). The ceilings are
# the figures measured at commit time (docs/results.md, "smartLoc Berlin") plus 10 %: the solutions
# move by centimetres with the order of floating-point sums and the LM stopping tolerance, so only
# a real regression of the methods crosses them.
set -uo pipefail
canyon=$1 input=$2 gt=$3 out=$4
rm -rf "$out"; mkdir -p "$out"
fail() { echo "FAIL: $*"; exit 1; }
metric() { awk -F, -v m="$2" -v c="$3" 'NR==1{for(i=1;i<=NF;i++) if($i==c) k=i} $1==m{print $k}' "$1/summary.csv"; }
lt() { awk -v a="$1" -v b="$2" 'BEGIN{exit !(a != "" && b != "" && a < b)}'; }

"$canyon" compare --smartloc "$input" --truth "$gt" --out "$out/cmp" > "$out/table.txt" || fail "compare exited non-zero"
cat "$out/table.txt"
wls=$(metric "$out/cmp" WLS rmse_m); wlsmax=$(metric "$out/cmp" WLS max_m)
for m in FGO FGO-CV; do
  r=$(metric "$out/cmp" $m rmse_m); x=$(metric "$out/cmp" $m max_m); a=$(metric "$out/cmp" $m availability)
  lt "$r" "$wls" || fail "$m RMSE $r is not below WLS $wls"
  lt "$x" "$wlsmax" || fail "$m MAX $x is not below WLS $wlsmax"
  [ "$a" = "1.0000" ] || fail "$m availability $a: an epoch without a solution"
done
# measured: FGO 28.96 / 82.87 m, FGO-CV 25.00 / 78.93 m (RMSE / MAX)
lt "$(metric "$out/cmp" FGO rmse_m)" 31.9 || fail "FGO RMSE above its measured 28.96 m + 10 %"
lt "$(metric "$out/cmp" FGO max_m)" 91.2 || fail "FGO MAX above its measured 82.87 m + 10 %"
lt "$(metric "$out/cmp" FGO-CV rmse_m)" 27.5 || fail "FGO-CV RMSE above its measured 25.00 m + 10 %"
lt "$(metric "$out/cmp" FGO-CV max_m)" 86.8 || fail "FGO-CV MAX above its measured 78.93 m + 10 %"
for m in WLS FGO FGO-CV FGO-CV-SMM; do
  rows=$(($(wc -l < "$out/cmp/tracks/$m.csv") - 1))
  [ "$rows" -eq 1372 ] || fail "$m: $rows rows, expected one per epoch (1372)"
done
for m in PDR EKF-PDR FGO-PDR FGO-PDR-CV-SMM; do
  grep -q "^$m .*not run: no IMU data" "$out/table.txt" || fail "$m: expected 'not run: no IMU data'"
done
[ -s "$out/cmp/report.html" ] || fail "no report.html"

# Bad input: a PDR method, --nav with --smartloc, a truth file given as input: message and non-zero exit, no file.
expect_error() {  # expected-message output-file args...
  msg=$1 file=$2; shift 2
  "$canyon" "$@" > "$out/err.txt" 2>&1 && fail "'$*' exited 0"
  grep -q -e "$msg" "$out/err.txt" || { cat "$out/err.txt"; fail "'$*': expected message '$msg'"; }
  [ ! -e "$file" ] || fail "'$*' left $file"
}
expect_error "needs IMU data" "$out/a.csv" run --method FGO-PDR --smartloc "$input" --out "$out/a.csv"
expect_error "give no --nav" "$out/b.csv" run --method FGO --smartloc "$input" --nav "$gt" --out "$out/b.csv"
expect_error "give this file as --truth" "$out/c.csv" run --method FGO --smartloc "$gt" --out "$out/c.csv"
expect_error "covers none of the 1372 epochs" "$out/e/summary.csv" compare --smartloc "$input" \
  --truth "$(dirname "$0")/../../data/gsdc2021-pixel5/ground_truth.csv" --out "$out/e"
expect_error "--nav is required" "$out/d.csv" run --method FGO --obs "$gt" --out "$out/d.csv"
"$canyon" run --method FGO-CV --smartloc "$input" --out "$out/run.csv" --format pos || fail "run --format pos"
[ "$(grep -vc '^%' "$out/run.csv")" -eq 1372 ] || fail "pos file without one record per epoch"
echo "PASS"
