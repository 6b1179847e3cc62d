#!/usr/bin/env bash
# Data safety of the canyon tool: inputs never overwritten, outputs checked before anything is read,
# devices/FIFOs/symbolic links written through, method names, simulate arguments, messages.
# Usage: safety_test.sh CASE CANYON DATA_DIR SOURCE_DIR OUT_DIR
# Every mangled or special input is made here from the bundled data.
set -uo pipefail
case_name=$1 canyon=$2 data=$3 src=$4 out=$5
rm -rf "$out"; mkdir -p "$out"
out=$(cd "$out" && pwd)
fail() { echo "FAIL: $*"; exit 1; }
log="$data/sim/dense-urban/gnss_log.txt" nav="$data/nagoya-septentrio-static/base.nav" truth="$data/sim/dense-urban/truth.csv"
n=0
# refused MESSAGE ARGS...: canyon with ARGS must exit non-zero saying MESSAGE, the prefix once
refused() {
  local message=$1; shift
  n=$((n + 1))
  "$canyon" "$@" > "$out/o$n.txt" 2> "$out/e$n.txt" && fail "accepted: $*"
  grep -qF -- "$message" "$out/e$n.txt" || fail "message for '$*' lacks '$message': $(cat "$out/e$n.txt")"
  grep -q "canyon: .*canyon: " "$out/e$n.txt" && fail "prefix twice: $(cat "$out/e$n.txt")"
  echo "ok: $message"
}
# accepted ARGS...: canyon with ARGS must succeed
accepted() {
  n=$((n + 1))
  "$canyon" "$@" > "$out/o$n.txt" 2> "$out/e$n.txt" || fail "refused: $* ($(cat "$out/e$n.txt"))"
  grep -q "canyon: .*canyon: " "$out/e$n.txt" && fail "prefix twice: $(cat "$out/e$n.txt")"
  true
}
# same FILE COPY: FILE still has the bytes of COPY
same() { cmp -s "$1" "$2" || fail "$1 was changed"; }

case $case_name in
overwrite_inputs)
  # Every input option given again as --out (or --filtered-out): refused before anything is read.
  d="$out/in"; mkdir -p "$d"
  cp "$log" "$d/log.txt"; cp "$nav" "$d/base.nav"; cp "$truth" "$d/truth.csv"
  cp "$data/rtklib-testdata/07590920.05o" "$d/obs.05o"; cp "$data/rtklib-testdata/07590920.05n" "$d/obs.05n"
  echo '{"kernel": "huber:1.5"}' > "$d/cfg.json"
  head -3 "$data/sim/dense-urban/steps.csv" > "$d/imu.csv"
  cp -r "$d" "$out/orig"
  L=(--log "$d/log.txt" --nav "$d/base.nav")
  refused "--out '$d/log.txt' is the input --log '$d/log.txt'" run --method FGO "${L[@]}" --out "$d/log.txt"
  refused "is the input --nav" run --method FGO "${L[@]}" --out "$d/base.nav"
  refused "is the input --nav" run --method WLS --obs "$d/obs.05o" --nav "$d/obs.05n" --nav "$d/base.nav" --out "$d/base.nav"
  refused "is the input --obs" run --method WLS --obs "$d/obs.05o" --nav "$d/obs.05n" --out "$d/obs.05o"
  refused "is the input --truth" run --method FGO "${L[@]}" --truth "$d/truth.csv" --out "$d/truth.csv"
  refused "is the input --imu" run --method FGO-PDR "${L[@]}" --imu "$d/imu.csv" --out "$d/imu.csv"
  refused "is the input --config" run --method FGO "${L[@]}" --config "$d/cfg.json" --out "$d/cfg.json"
  refused "is the input --smartloc" run --method WLS --smartloc "$d/log.txt" --out "$d/log.txt"
  refused "--filtered-out '$d/log.txt' is the input --log" run --method FGO "${L[@]}" --stream \
    --filtered-out "$d/log.txt" --out "$out/s.csv"
  # the same file under other spellings: ./, .., a hard link, a symbolic link
  refused "is the input --log" run --method FGO "${L[@]}" --out "$d/./sub/../log.txt"
  ln "$d/log.txt" "$out/hard.txt"; ln -s "$d/log.txt" "$out/soft.txt"
  refused "is the input --log" run --method FGO "${L[@]}" --out "$out/hard.txt"
  refused "is the input --log" run --method FGO "${L[@]}" --out "$out/soft.txt"
  (cd "$d" && "$canyon" run --method FGO --log log.txt --nav base.nav --out "$d/log.txt" 2> "$out/rel.txt") &&
    fail "relative input, absolute output accepted"
  grep -q "is the input --log" "$out/rel.txt" || fail "relative spelling: $(cat "$out/rel.txt")"
  # two outputs naming one file
  refused "--out '$out/f.csv' and --filtered-out '$out/f.csv' are the same file" run --method FGO "${L[@]}" --stream \
    --filtered-out "$out/f.csv" --out "$out/f.csv"
  [ ! -e "$out/f.csv" ] && [ ! -e "$out/s.csv" ] || fail "a refused run wrote an output"
  # compare writes truth.csv (and the other files) into --out: none may be an input
  refused "'$d/truth.csv' is the input --truth '$d/truth.csv'" compare "${L[@]}" --truth "$d/truth.csv" --out "$d"
  mkdir -p "$out/cmp/tracks"; cp "$log" "$out/cmp/tracks/WLS.csv"
  refused "is the input --log" compare --log "$out/cmp/tracks/WLS.csv" --nav "$d/base.nav" --truth "$d/truth.csv" \
    --out "$out/cmp" --methods WLS
  # simulate: the navigation file inside the output directory under a name simulate writes
  cp "$nav" "$out/sim_gnss_log.txt"; mkdir -p "$out/sim"; cp "$nav" "$out/sim/gnss_log.txt"
  refused "is the input --nav" simulate --nav "$out/sim/gnss_log.txt" --out "$out/sim" --duration 5
  same "$out/sim/gnss_log.txt" "$out/sim_gnss_log.txt"
  [ "$(ls "$out/sim")" = gnss_log.txt ] || fail "simulate wrote: $(ls "$out/sim")"
  for f in log.txt base.nav truth.csv obs.05o obs.05n cfg.json imu.csv; do same "$d/$f" "$out/orig/$f"; done
  [ "$(ls "$d")" = "$(ls "$out/orig")" ] || fail "files appeared among the inputs: $(ls "$d")"
  same "$out/cmp/tracks/WLS.csv" "$log"
  ;;
special_outputs)
  L=(run --method WLS --log "$log" --nav "$nav")
  rows=302  # header + one row per epoch
  # a character device is written through, not replaced by a regular file. As root the test makes its
  # own null device first (a regression must not replace the system's /dev/null).
  null=/dev/null
  [ "$(id -u)" -eq 0 ] && mknod -m 666 "$out/null" c 1 3 && null="$out/null"
  accepted "${L[@]}" --out "$null"
  [ -c "$null" ] || fail "$null is no longer a character device"
  # then the system's (written through both as a character device and as a path under /dev)
  accepted "${L[@]}" --out /dev/null
  [ -c /dev/null ] || fail "/dev/null is no longer a character device"
  # a FIFO: written through (read by cat), still a FIFO
  mkfifo "$out/fifo"
  cat "$out/fifo" > "$out/from_fifo.csv" & reader=$!
  accepted "${L[@]}" --out "$out/fifo"
  wait $reader
  [ -p "$out/fifo" ] || fail "the FIFO was replaced"
  [ "$(wc -l < "$out/from_fifo.csv")" -eq $rows ] || fail "FIFO reader got $(wc -l < "$out/from_fifo.csv") lines"
  # /dev/stdout redirected to a file: written through
  "$canyon" "${L[@]}" --out /dev/stdout > "$out/stdout.csv" 2> /dev/null || fail "--out /dev/stdout"
  [ "$(wc -l < "$out/stdout.csv")" -eq $rows ] || fail "/dev/stdout got $(wc -l < "$out/stdout.csv") lines"
  # a symbolic link: followed (the target gets the track), the link survives; also a dangling one
  mkdir -p "$out/real"; echo old > "$out/real/t.csv"
  ln -s real/t.csv "$out/link.csv"; ln -s real/new.csv "$out/dangling.csv"
  accepted "${L[@]}" --out "$out/link.csv"
  accepted "${L[@]}" --out "$out/dangling.csv"
  for l in link dangling; do [ -L "$out/$l.csv" ] || fail "$l.csv is no longer a symbolic link"; done
  [ "$(wc -l < "$out/real/t.csv")" -eq $rows ] || fail "link target not written"
  [ "$(wc -l < "$out/real/new.csv")" -eq $rows ] || fail "dangling link target not created"
  # stream: the smoothed track through a link, the filtered rows into a FIFO
  mkfifo "$out/ffifo"
  cat "$out/ffifo" > "$out/filtered.csv" & reader=$!
  accepted run --method FGO --log "$log" --nav "$nav" --stream --filtered-out "$out/ffifo" --out "$out/link.csv"
  wait $reader
  [ "$(wc -l < "$out/filtered.csv")" -eq $rows ] || fail "filtered FIFO got $(wc -l < "$out/filtered.csv") lines"
  [ -L "$out/link.csv" ] && [ "$(wc -l < "$out/real/t.csv")" -eq $rows ] || fail "stream --out through a link"
  # no temporary left anywhere
  ls -a "$out" "$out/real" | grep -q partial && fail "a .partial file was left"
  # a full disk (/dev/full: every write fails with ENOSPC) is an error in every track format, not a
  # truncated track reported as written
  if [ -c /dev/full ]; then
    for f in csv pos kml geojson gpx nmea; do refused "write error" "${L[@]}" --out /dev/full --format $f; done
  fi
  # a directory as --out: refused up front
  refused "is a directory" "${L[@]}" --out "$out/real"
  refused "exists and is not a directory" compare --log "$log" --nav "$nav" --truth "$truth" --out "$out/real/t.csv"
  refused "exists and is not a directory" simulate --nav "$nav" --out "$out/real/t.csv" --duration 5
  ;;
output_options)
  L=(run --method WLS --log "$log" --nav "$nav")
  # --format checked before the solve: --filtered-out is not even created
  refused "--format xml: expected csv, pos, kml, geojson, gpx or nmea" run --method FGO --log "$log" --nav "$nav" --stream \
    --filtered-out "$out/f.csv" --out "$out/t.xml" --format xml
  [ ! -e "$out/f.csv" ] || fail "--filtered-out written before --format was checked"
  # --out "": nothing left behind (the old writer left ./.partial)
  mkdir -p "$out/cwd"
  (cd "$out/cwd" && "$canyon" "${L[@]}" --out "" 2> ../empty.txt) && fail "--out '' accepted"
  grep -q -- "--out: empty file name" "$out/empty.txt" || fail "--out '': $(cat "$out/empty.txt")"
  [ -z "$(ls -A "$out/cwd")" ] || fail "--out '' left $(ls -A "$out/cwd")"
  refused "--filtered-out: empty file name" run --method FGO --log "$log" --nav "$nav" --stream --filtered-out "" \
    --out "$out/s.csv"
  # a missing folder of --out is created
  accepted "${L[@]}" --out "$out/no/such/dir/t.csv"
  [ -s "$out/no/such/dir/t.csv" ] || fail "--out in a missing folder: nothing written"
  refused "--out: empty directory name" compare --log "$log" --nav "$nav" --truth "$truth" --out ""
  # an unwritable directory: as an unprivileged user (root may write anywhere)
  mkdir -p "$out/ro"; chmod 555 "$out/ro"
  as_user=()
  if [ "$(id -u)" -eq 0 ]; then
    command -v setpriv > /dev/null && setpriv --reuid=65534 --regid=65534 --clear-groups "$canyon" --version > /dev/null 2>&1 &&
      setpriv --reuid=65534 --regid=65534 --clear-groups head -c1 "$log" > /dev/null 2>&1 &&
      as_user=(setpriv --reuid=65534 --regid=65534 --clear-groups)
  else
    as_user=(env)
  fi
  if [ ${#as_user[@]} -gt 0 ]; then
    "${as_user[@]}" "$canyon" "${L[@]}" --out "$out/ro/t.csv" 2> "$out/ro.txt" && fail "unwritable directory accepted"
    grep -q "cannot write in the directory $out/ro: Permission denied" "$out/ro.txt" || fail "unwritable: $(cat "$out/ro.txt")"
    [ ! -e "$out/ro/t.csv" ] || fail "wrote into the read-only directory"
    echo "ok: unwritable directory"
  else
    echo "skip: no unprivileged user to check an unwritable directory"
  fi
  # the format from the --out extension when --format is absent
  accepted "${L[@]}" --out "$out/t.kml"
  head -1 "$out/t.kml" | grep -q '^<?xml' && grep -q "<coordinates>" "$out/t.kml" || fail "t.kml is not KML"
  accepted "${L[@]}" --out "$out/t.POS"
  grep -q "^%  GPST" "$out/t.POS" || fail "t.POS is not RTKLIB pos"
  accepted "${L[@]}" --out "$out/t.geojson"
  grep -q '"LineString"' "$out/t.geojson" || fail "t.geojson is not GeoJSON"
  accepted "${L[@]}" --out "$out/t.txt"
  head -1 "$out/t.txt" | grep -q "^gps_week,gps_tow," || fail "t.txt is not the CSV"
  accepted "${L[@]}" --out "$out/k.kml" --format csv
  head -1 "$out/k.kml" | grep -q "^gps_week,gps_tow," || fail "--format csv did not win over the extension"
  ;;
method_names)
  accepted run --method wls --log "$log" --nav "$nav" --out "$out/w.csv"
  grep -q "^WLS: 301 epochs" "$out/e$n.txt" || fail "canonical name not printed: $(cat "$out/e$n.txt")"
  accepted run --method fgo-cv --log "$log" --nav "$nav" --out "$out/f.csv" --stream
  grep -q "^FGO-CV (incremental): 301 epochs" "$out/e$n.txt" || fail "stream: $(cat "$out/e$n.txt")"
  refused "unknown method 'FG0' (one of WLS, PDR, FGO, EKF-PDR, FGO-CV" compare --log "$log" --nav "$nav" \
    --truth "$truth" --out "$out/c1" --methods WLS,FG0
  [ ! -e "$out/c1" ] || fail "compare with an unknown method wrote $out/c1"
  refused "canyon: error: unknown method 'XYZ'" run --method XYZ --log "$log" --nav "$nav" --out "$out/x.csv"
  accepted compare --log "$log" --nav "$nav" --truth "$truth" --out "$out/c2" --methods pdr,Wls,WLS
  [ "$(cut -d, -f1 "$out/c2/summary.csv" | tr '\n' ' ')" = "method WLS PDR " ] ||
    fail "compare --methods pdr,Wls,WLS: $(cut -d, -f1 "$out/c2/summary.csv" | tr '\n' ' ')"
  [ -s "$out/c2/tracks/WLS.csv" ] && [ -s "$out/c2/tracks/PDR.csv" ] && [ -s "$out/c2/report.html" ] || fail "compare files"
  # `canyon report` on the folder compare wrote
  rm "$out/c2/report.html"
  accepted report "$out/c2"
  [ -s "$out/c2/report.html" ] || fail "canyon report wrote no report.html"
  # report.html a symbolic link to a file the report reads: refused, the file kept
  cp "$out/c2/summary.csv" "$out/summary.orig"
  rm "$out/c2/report.html"; ln -s summary.csv "$out/c2/report.html"
  refused "is the input of the report '$out/c2/summary.csv'" report "$out/c2"
  same "$out/c2/summary.csv" "$out/summary.orig"
  ;;
simulate_args)
  refused "--duration '-5': expected a number of seconds > 0" simulate --nav "$nav" --out "$out/s1" --duration -5
  refused "--duration 'nan'" simulate --nav "$nav" --out "$out/s1" --duration nan
  refused "--duration 'inf'" simulate --nav "$nav" --out "$out/s1" --duration inf
  refused "--duration '0'" simulate --nav "$nav" --out "$out/s1" --duration 0
  refused "--seed '-1': expected a whole number from 0 to 18446744073709551615" simulate --nav "$nav" --out "$out/s1" --seed -1
  refused "--seed '18446744073709551616'" simulate --nav "$nav" --out "$out/s1" --seed 18446744073709551616
  refused "--seed '1.5'" simulate --nav "$nav" --out "$out/s1" --seed 1.5
  [ ! -e "$out/s1" ] || fail "a refused simulate wrote $out/s1"
  other="$data/gsdc-excerpts/rinex/nav/brdc1180.21n"
  refused "the navigation data ($other: ephemerides from 2021-" simulate --nav "$other" --out "$out/s2" --duration 5
  grep -q "do not cover the scenario time" "$out/e$n.txt" || fail "coverage message: $(cat "$out/e$n.txt")"
  grep -q "2024-06-24T08:20:00 GPST to 2024-06-24T08:20:05 GPST" "$out/e$n.txt" || fail "the scenario time is not named: $(cat "$out/e$n.txt")"
  [ ! -e "$out/s2/gnss_log.txt" ] || fail "a log was written for an uncovered scenario"
  accepted simulate --nav "$nav" --out "$out/s3" --duration 5 --seed 18446744073709551615
  [ "$(grep -c '^Raw,' "$out/s3/gnss_log.txt")" -gt 0 ] || fail "no Raw rows simulated"
  grep -q "^seed 18446744073709551615$" "$out/s3/scenario.txt" || fail "seed not kept: $(grep seed "$out/s3/scenario.txt")"
  ls -a "$out/s3" | grep -q partial && fail "a .partial file was left"
  ;;
messages)
  # --version: the project version of the top-level CMakeLists.txt
  v=$(sed -n 's/^project(canyon VERSION \([0-9.]*\).*/\1/p' "$src/CMakeLists.txt")
  [ -n "$v" ] || fail "no version in $src/CMakeLists.txt"
  [ "$("$canyon" --version)" = "canyon $v" ] || fail "--version: $("$canyon" --version)"
  # a NUL byte in the Svid field of a Raw row: the warning names the row and goes on past the NUL
  raw=$(grep -n '^Raw,' "$log" | sed -n 10p | cut -d: -f1)
  sed "${raw}s/,/,4\x00x/11" "$log" > "$out/nul.txt"
  [ "$(tr -cd '\000' < "$out/nul.txt" | wc -c)" -eq 1 ] || fail "the mangled log has no NUL"
  accepted run --method WLS --log "$out/nul.txt" --nav "$nav" --out "$out/nul.csv"
  grep -a "malformed row" "$out/e$n.txt" | grep -q "nul.txt:$raw: .*4\\\\x00x" || fail "NUL warning: $(cat -v "$out/e$n.txt")"
  [ "$(tr -cd '\000' < "$out/e$n.txt" | wc -c)" -eq 0 ] || fail "a NUL byte was printed"
  # an escape sequence in a --set value is printed escaped
  refused "bad value '1\\x1b[31mx'" run --method FGO --log "$log" --nav "$nav" --set "cv_sigma_mps=1$(printf '\033')[31mx" \
    --out "$out/esc.csv"
  # unreadable inputs: the operating system's reason
  refused "$out" run --method WLS --log "$out" --nav "$nav" --out "$out/d.csv"
  refused "$out/missing.txt" run --method WLS --log "$out/missing.txt" --nav "$nav" --out "$out/d.csv"
  cp "$log" "$out/locked.txt"; chmod 000 "$out/locked.txt"
  if [ "$(id -u)" -ne 0 ]; then
    refused "locked.txt: cannot open file for reading: Permission denied" run --method WLS --log "$out/locked.txt" \
      --nav "$nav" --out "$out/d.csv"
  elif command -v setpriv > /dev/null && setpriv --reuid=65534 --regid=65534 --clear-groups "$canyon" --version > /dev/null 2>&1 &&
    setpriv --reuid=65534 --regid=65534 --clear-groups head -c1 "$nav" > /dev/null 2>&1; then
    chmod 777 "$out"
    setpriv --reuid=65534 --regid=65534 --clear-groups test -w "$out" || fail "nobody cannot reach $out"
    setpriv --reuid=65534 --regid=65534 --clear-groups "$canyon" run --method WLS --log "$out/locked.txt" --nav "$nav" \
      --out "$out/d.csv" 2> "$out/locked_err.txt" && fail "a file of mode 000 was read"
    grep -q "locked.txt: cannot open file for reading: Permission denied" "$out/locked_err.txt" ||
      fail "mode 000: $(cat "$out/locked_err.txt")"
    echo "ok: mode 000 as nobody"
  else
    echo "skip: no unprivileged user to read a file of mode 000"
  fi
  [ ! -e "$out/d.csv" ] || fail "an output was written for an unreadable input"
  ;;
stream_lag)
  refused "--lag is the window of --smoother fixed-lag; the incremental smoother has none" run --method FGO \
    --log "$log" --nav "$nav" --stream --smoother incremental --lag 5 --out "$out/x.csv"
  refused "--lag is the window of --smoother fixed-lag" run --method FGO --log "$log" --nav "$nav" --stream --lag 5 \
    --out "$out/x.csv"
  refused "--lag must be a positive number" run --method FGO --log "$log" --nav "$nav" --stream --smoother fixed-lag \
    --lag nan --out "$out/x.csv"
  [ ! -e "$out/x.csv" ] || fail "a refused run wrote its output"
  ;;
*) fail "unknown case $case_name" ;;
esac
echo "PASS: $case_name"
