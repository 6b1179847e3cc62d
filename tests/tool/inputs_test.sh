#!/usr/bin/env bash
# The canyon tool's inputs: gzip/xz files read by content (outputs byte-identical to the plain run),
# truncated, Unix-compress and Hatanaka files refused naming the file, GSDC device_gnss.csv with its
# folder's ground truth, the --time-start/--time-end window, and --out/--format/--method handling.
# Usage: inputs_test.sh CASE CANYON DATA_DIR OUT_DIR
set -uo pipefail
case_name=$1 canyon=$2 data=$3 out=$4
rm -rf "$out"; mkdir -p "$out"
out=$(cd "$out" && pwd)
fail() { echo "FAIL: $*"; exit 1; }
log="$data/sim/dense-urban/gnss_log.txt" nav="$data/nagoya-septentrio-static/base.nav" truth="$data/sim/dense-urban/truth.csv"
# refused MESSAGE ARGS...: canyon with ARGS must exit non-zero saying MESSAGE
refused() {
  local message=$1; shift
  "$canyon" "$@" > "$out/stdout.txt" 2> "$out/stderr.txt" && fail "accepted: $*"
  grep -qF -- "$message" "$out/stderr.txt" || fail "message for '$*' lacks '$message': $(cat "$out/stderr.txt")"
  echo "ok: $message"
}
# value of column COL for method M in DIR/summary.csv
metric() { awk -F, -v m="$2" -v c="$3" 'NR==1{for(i=1;i<=NF;i++) if($i==c) k=i} $1==m{print $k}' "$1/summary.csv"; }
finite() { awk -v a="$1" 'BEGIN{exit !(a != "" && a == a + 0 && a < 1e6)}'; }

case $case_name in
compressed)
  # names without .gz/.xz: the content decides
  gzip -c "$nav" > "$out/nav.rnx"; xz -c "$log" > "$out/log.txt"; gzip -c "$truth" > "$out/truth.gz"
  xz -c "$nav" > "$out/nav.xz"; gzip -c "$log" > "$out/log.gz"
  "$canyon" run --method FGO-CV --log "$log" --nav "$nav" --out "$out/plain.csv" > /dev/null || fail "plain run"
  "$canyon" run --method FGO-CV --log "$out/log.txt" --nav "$out/nav.rnx" --out "$out/packed.csv" > /dev/null ||
    fail "run on xz log + gzip nav"
  cmp "$out/plain.csv" "$out/packed.csv" || fail "run: track from compressed inputs differs"
  "$canyon" run --method WLS --log "$out/log.gz" --nav "$out/nav.xz" --out "$out/packed2.csv" > /dev/null || fail "gz log, xz nav"
  "$canyon" run --method WLS --log "$log" --nav "$nav" --out "$out/plain2.csv" > /dev/null || fail "plain WLS"
  cmp "$out/plain2.csv" "$out/packed2.csv" || fail "run: WLS track from gz log + xz nav differs"
  "$canyon" compare --log "$log" --nav "$nav" --truth "$truth" --methods WLS,FGO-CV --out "$out/c_plain" > /dev/null ||
    fail "plain compare"
  "$canyon" compare --log "$out/log.txt" --nav "$out/nav.rnx" --truth "$out/truth.gz" --methods WLS,FGO-CV \
    --out "$out/c_packed" > /dev/null || fail "compare on compressed inputs"
  for m in WLS FGO-CV; do
    cmp "$out/c_plain/tracks/$m.csv" "$out/c_packed/tracks/$m.csv" || fail "compare: track $m differs"
  done
  cmp "$out/c_plain/summary.csv" "$out/c_packed/summary.csv" || fail "compare: summaries differ"
  [ "$(wc -l < "$out/c_plain/summary.csv")" -eq 3 ] || fail "summary rows: $(cat "$out/c_plain/summary.csv")"
  echo "ok: gzip and xz inputs give byte-identical tracks"
  ;;
compressed_errors)
  gzip -c "$nav" > "$out/nav.gz"
  head -c 2000 "$out/nav.gz" > "$out/cut.gz"
  refused "$out/cut.gz: truncated gzip data" run --method WLS --log "$log" --nav "$out/cut.gz" --out "$out/t.csv"
  { head -c 20 "$out/nav.gz"; head -c 3000 /dev/zero; } > "$out/bad.gz"
  refused "$out/bad.gz: corrupt gzip data" run --method WLS --log "$log" --nav "$out/bad.gz" --out "$out/t.csv"
  xz -c "$log" | head -c 5000 > "$out/cut.xz"
  refused "$out/cut.xz: truncated xz data" run --method WLS --log "$out/cut.xz" --nav "$nav" --out "$out/t.csv"
  printf '\037\235\220abc' > "$out/nav.Z"
  refused "$out/nav.Z: Unix compress (.Z) is not supported; decompress it with \`uncompress\` or \`gzip -d\`" \
    run --method WLS --log "$log" --nav "$out/nav.Z" --out "$out/t.csv"
  printf '%-20s%-40s%-20s\n' "3.0" "COMPACT RINEX FORMAT" "CRINEX VERS   / TYPE" > "$out/site.crx"
  printf '%-60s%-20s\n' "RNX2CRX ver.4.0.7" "CRINEX PROG / DATE" >> "$out/site.crx"
  refused "$out/site.crx: Hatanaka-compressed RINEX (COMPACT RINEX FORMAT) is not supported; convert it with \`CRX2RNX\`" \
    run --method WLS --obs "$out/site.crx" --nav "$nav" --out "$out/t.csv"
  gzip -c "$out/site.crx" > "$out/site.21d.gz"
  refused "$out/site.21d.gz: Hatanaka-compressed RINEX" run --method WLS --obs "$out/site.21d.gz" --nav "$nav" --out "$out/t.csv"
  [ ! -e "$out/t.csv" ] || fail "a refused input left $out/t.csv"
  ;;
gsdc)
  g="$data/gsdc-excerpts/google_decimeter_2022"
  "$canyon" compare --gsdc "$g/device_gnss.csv" --nav "$data/gsdc-excerpts/rinex/nav/brdc1190.21n" --methods WLS,FGO-CV \
    --out "$out/c" > "$out/stdout.txt" || fail "compare --gsdc exited non-zero"
  cat "$out/stdout.txt" "$out/c/summary.csv"
  grep -qF -- "--gsdc: --truth $g/ground_truth.csv from its folder" "$out/stdout.txt" || fail "truth not announced"
  for m in WLS FGO-CV; do
    r=$(metric "$out/c" $m rmse_m)
    finite "$r" || fail "$m rmse_m '$r' is not finite"
  done
  [ "$(($(wc -l < "$out/c/tracks/WLS.csv") - 1))" -eq 6 ] || fail "WLS track: expected the excerpt's 6 epochs"
  # an explicit --truth wins over the folder's
  "$canyon" run --method wls --gsdc "$g/device_gnss.csv" --nav "$data/gsdc-excerpts/rinex/nav/brdc1190.21n" \
    --truth "$g/ground_truth.csv" --out "$out/w.csv" > "$out/run.txt" || fail "run --gsdc"
  grep -q "from its folder" "$out/run.txt" && fail "run --gsdc --truth: folder truth announced: $(cat "$out/run.txt")"
  grep -q "^truth WLS: rmse_m=" "$out/run.txt" || fail "run --gsdc --truth: $(cat "$out/run.txt")"
  ;;
time_window)
  # the log: 301 epochs at GPS week 2320, TOW 116400 .. 116700 s (GPST 2024-06-24 08:20:00, UTC 08:19:42);
  # bounds between epochs, as the epoch times carry the receiver's sub-microsecond offsets
  "$canyon" run --method WLS --log "$log" --nav "$nav" --time-start 116449.5 --time-end 2024-06-24T08:22:11.5Z \
    --out "$out/a.csv" > "$out/a.txt" || fail "TOW / ISO window"
  cat "$out/a.txt"
  grep -qF "time window 2024-06-24T08:20:49.5 GPST to 2024-06-24T08:22:29.5 GPST: 201 of the 301 epochs of $log removed, 100 kept" \
    "$out/a.txt" || fail "window count: $(cat "$out/a.txt")"
  [ "$(($(wc -l < "$out/a.csv") - 1))" -eq 100 ] || fail "track rows: $(($(wc -l < "$out/a.csv") - 1)), expected 100"
  "$canyon" run --method WLS --log "$log" --nav "$nav" --time-start 2320:116449.5 --time-end 2320:116549.5 \
    --out "$out/b.csv" > "$out/b.txt" || fail "WEEK:TOW window"
  cmp "$out/a.csv" "$out/b.csv" || fail "WEEK:TOW and TOW/ISO windows differ"
  head -1 "$out/b.csv" | grep -q "^gps_week,gps_tow," || fail "columns: $(head -1 "$out/b.csv")"
  [ "$(awk -F, 'NR==2{print $1 ":" $2}' "$out/b.csv")" = "2320:116450.000" ] || fail "first epoch: $(sed -n 2p "$out/b.csv")"
  [ "$(awk -F, 'END{print $2}' "$out/b.csv")" = "116549.000" ] || fail "last epoch: $(tail -1 "$out/b.csv")"
  "$canyon" compare --log "$log" --nav "$nav" --truth "$truth" --methods WLS --time-end 116499.5 --out "$out/c" \
    > "$out/c.txt" || fail "compare with --time-end"
  grep -q "201 of the 301 epochs of $log removed, 100 kept" "$out/c.txt" || fail "compare window: $(cat "$out/c.txt")"
  refused "--time-start '2320:abc': expected WEEK:TOW" run --method WLS --log "$log" --nav "$nav" --time-start 2320:abc \
    --out "$out/x.csv"
  refused "--time-end 116400 is before --time-start 116500" run --method WLS --log "$log" --nav "$nav" \
    --time-start 116500 --time-end 116400 --out "$out/x.csv"
  refused "no epoch inside the time window" run --method WLS --log "$log" --nav "$nav" --time-start 2320:500000 \
    --out "$out/x.csv"
  ;;
out_options)
  L=(run --log "$log" --nav "$nav" --method fgo-cv-smm)
  "$canyon" "${L[@]}" --out "$out/a/b/track.kml" > /dev/null 2> "$out/e1.txt" || fail "run into a/b: $(cat "$out/e1.txt")"
  grep -q "<kml" "$out/a/b/track.kml" || fail "--out track.kml is not KML: $(head -c 200 "$out/a/b/track.kml")"
  "$canyon" "${L[@]}" --out "$out/t.json" > /dev/null || fail ".json"
  grep -q '"FeatureCollection"' "$out/t.json" || fail "--out t.json is not GeoJSON"
  "$canyon" "${L[@]}" --out "$out/t.pos" > /dev/null || fail ".pos"
  grep -q "^%" "$out/t.pos" || fail "--out t.pos is not a .pos file"
  "$canyon" "${L[@]}" --out "$out/t.GEOJSON" > /dev/null || fail ".GEOJSON"
  grep -q '"FeatureCollection"' "$out/t.GEOJSON" || fail "--out t.GEOJSON is not GeoJSON"
  "$canyon" "${L[@]}" --out "$out/t.gpx" > /dev/null || fail ".gpx"
  grep -q '<gpx version="1.1"' "$out/t.gpx" || fail "--out t.gpx is not GPX 1.1"
  "$canyon" "${L[@]}" --out "$out/t.Nmea" > /dev/null || fail ".Nmea"
  grep -q "^\$GNGGA," "$out/t.Nmea" || fail "--out t.Nmea is not NMEA: $(head -c 200 "$out/t.Nmea")"
  # an explicit --format that contradicts the extension: the user's choice, with a warning
  "$canyon" "${L[@]}" --out "$out/odd.kml" --format csv > /dev/null 2> "$out/e2.txt" || fail "--format csv into .kml"
  head -1 "$out/odd.kml" | grep -q "^gps_week,gps_tow," || fail "--format csv not kept: $(head -c 200 "$out/odd.kml")"
  grep -q "warning: --format csv writes csv into '$out/odd.kml', whose extension .kml says kml" "$out/e2.txt" ||
    fail "no warning: $(cat "$out/e2.txt")"
  "$canyon" "${L[@]}" --out "$out/t.csv" > "$out/o3.txt" 2> "$out/e3.txt" || fail "csv"
  grep -q "warning" "$out/e3.txt" && fail "warning without a contradiction: $(cat "$out/e3.txt")"
  grep -q "^FGO-CV-SMM: 301 epochs" "$out/o3.txt" "$out/e3.txt" || fail "--method fgo-cv-smm: $(cat "$out/e3.txt")"
  ;;
ephemeris_coverage)
  # A GPS-only navigation file beside a GPS + GLONASS + Galileo phone log: the unused systems named,
  # with the remedy; a navigation file covering every observed system: no such warning.
  "$canyon" run --method WLS --obs "$data/gsdc2021-pixel5/Pixel5_GnssLog.21o.xz" \
    --nav "$data/gsdc-excerpts/rinex/nav/brdc1180.21n" --out "$out/p5.csv" > /dev/null 2> "$out/p5.err" || fail "Pixel 5 run"
  for want in "no ephemeris for 6 of 6 GLONASS, 7 of 7 Galileo satellites" "no GLONASS or Galileo ephemeris at all" \
              "mixed-constellation navigation file"; do
    grep -qF -- "$want" "$out/p5.err" || fail "GPS-only nav: warning lacks '$want': $(cat "$out/p5.err")"
  done
  grep -q "GPS satellites" "$out/p5.err" && fail "GPS satellites reported without ephemeris: $(cat "$out/p5.err")"
  "$canyon" run --method WLS --log "$log" --nav "$nav" --out "$out/du.csv" > /dev/null 2> "$out/du.err" || fail "dense-urban run"
  grep -q "have no ephemeris" "$out/du.err" && fail "full navigation data: spurious warning: $(cat "$out/du.err")"
  echo "ok: ephemeris coverage"
  ;;
*) fail "unknown case $case_name" ;;
esac
echo "PASS $case_name"
