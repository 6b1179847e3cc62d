#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The tool's track formats read back by independent programs: RTKLIB's pos2kml (.pos, NMEA), gpsbabel
# (KML, GPX, NMEA; it verifies NMEA checksums) and xmllint (KML and GPX well-formed). Each file
# must give the points of the tool's own CSV track of the same run: count, time, lat/lon, height.
# Usage: track_formats_test.sh CASE CANYON DATA_DIR OUT_DIR [PIXEL5_OBS]. Exit 77 (ctest SKIP) when
# a program the case needs is not installed (Debian: rtklib, gpsbabel, libxml2-utils).
set -uo pipefail
case_name=$1 canyon=$2 data=$3 out=$4 pixel5=${5:-}
rm -rf "$out"; mkdir -p "$out"
fail() { echo "FAIL: $*"; exit 1; }
need() { command -v "$1" >/dev/null || { echo "SKIP: $1 not installed (apt-get install -y $2)"; exit 77; }; }
log="$data/sim/dense-urban/gnss_log.txt" nav="$data/nagoya-septentrio-static/base.nav"
method=FGO-PDR-CV-SMM
# run FORMAT: the track of the dense-urban walk as $out/t.FORMAT
run() { "$canyon" run --method $method --log "$log" --nav "$nav" --out "$out/t.$1" 2> "$out/run_$1.txt" || fail "run $1: $(cat "$out/run_$1.txt")"; }
# reference.csv: unix_ms,lat,lon,height,status of the CSV rows with a position
reference() {
  run csv
  awk -F, 'NR==1{for(i=1;i<=NF;i++) c[$i]=i; next} $(c["lat_deg"]) != "" {print $(c["unix_ms"]) "," $(c["lat_deg"]) "," $(c["lon_deg"]) "," $(c["height_m"]) "," $(c["status"])}' \
    "$out/t.csv" > "$out/reference.csv"
  [ -s "$out/reference.csv" ] || fail "no positioned row in the CSV track"
}
# same A B [STATUS_FILTER]: files of unix_ms,lat,lon,height agree row by row with the reference
# (rows whose status matches STATUS_FILTER): times within 1 ms (time 0: a point without time, not
# compared), lat/lon within 1e-8 deg, height 1 mm
same() {
  awk -F, -v want="${3:-.}" 'NR==FNR{if($5 ~ want){n++; t[n]=$1; la[n]=$2; lo[n]=$3; h[n]=$4}; next}
    {m++; if(m>n) {print "extra point " m; bad=1; exit}
     d=$1-t[m]; if(d<0)d=-d; if($1 != 0 && d>1) {print "point " m ": time " $1 " != " t[m]; bad=1}
     d=$2-la[m]; if(d<0)d=-d; if(d>1e-8) {print "point " m ": lat " $2 " != " la[m]; bad=1}
     d=$3-lo[m]; if(d<0)d=-d; if(d>1e-8) {print "point " m ": lon " $3 " != " lo[m]; bad=1}
     if(h[m] != "" && $4 != "") {d=$4-h[m]; if(d<0)d=-d; if(d>1.001e-3) {print "point " m ": height " $4 " != " h[m]; bad=1}}}
    END{if(m != n) {print m " points, expected " n; bad=1}; exit bad}' "$1" "$2" || fail "$2 differs from the track"
}
cat > "$out/points.style" <<'EOF'
FIELD_DELIMITER COMMA
RECORD_DELIMITER NEWLINE
OFIELD TIMET_TIME_MS, "", "%lld"
OFIELD LAT_DECIMAL, "", "%.9f"
OFIELD LON_DECIMAL, "", "%.9f"
OFIELD ALT_METERS, "", "%.3f"
EOF
# pos2kml_same FILE [STATUS_FILTER]: RTKLIB's pos2kml converts FILE (.pos or NMEA) and its track (one
# "lon,lat,h" line per solution in its LineString) has the reference's lat/lon within 1e-8 deg
pos2kml_same() {
  pos2kml -o "$out/pos2kml.kml" "$1" || fail "pos2kml refused $1"
  awk '/<LineString>/{on=1} /<\/LineString>/{on=0} on && /^-?[0-9.]+,-?[0-9.]+,/ {print}' "$out/pos2kml.kml" |
    awk -F, -v want="${2:-.}" 'NR==FNR{if($5 ~ want){n++; la[n]=$2; lo[n]=$3}; next}
      {m++; d=$2-la[m]; if(d<0)d=-d; e=$1-lo[m]; if(e<0)e=-e; if(d>1e-8||e>1e-8) {print "point " m ": " $0; bad=1}}
      END{if(m!=n) {print m " points, expected " n; bad=1}; exit bad}' "$out/reference.csv" - ||
    fail "pos2kml's coordinates of $1 differ from the track"
}
# babel FORMAT FILE: the track points gpsbabel reads from FILE as unix_ms,lat,lon,height
babel() { gpsbabel -t -i "$1" -f "$2" -o xcsv,style="$out/points.style" -F - 2> "$out/babel_err.txt"; }

case $case_name in
pos2kml)
  need pos2kml rtklib
  reference; run pos
  grep -q "^% inp file  : $log\$" "$out/t.pos" || fail "no inp file line for the log"
  grep -q "^% inp file  : $nav\$" "$out/t.pos" || fail "no inp file line for the nav file"
  grep -q "^% obs start : .* GPST (week[0-9]* *[0-9.]*s)\$" "$out/t.pos" || fail "obs start line"
  grep -q "^% elev mask : 15.0 deg\$" "$out/t.pos" || fail "elev mask line"
  grep -q "^% ephemeris : broadcast\$" "$out/t.pos" || fail "ephemeris line"
  grep -q "^% tropo opt : saastamoinen\$" "$out/t.pos" || fail "tropo opt line"
  grep -q "^% ionos opt : broadcast\$" "$out/t.pos" || fail "ionos opt line"
  # the standard deviations come from the covariance: not all zero
  awk '!/^%/ && $8 > 0 && $9 > 0 && $10 > 0 {n++} END{exit !(n > 0)}' "$out/t.pos" || fail "sdn/sde/sdu all zero"
  pos2kml_same "$out/t.pos"
  echo "pos2kml: $(wc -l < "$out/reference.csv") points as in the track"
  ;;
kml|gpx)
  need gpsbabel gpsbabel; need xmllint libxml2-utils
  reference; run "$case_name"
  xmllint --noout "$out/t.$case_name" || fail "$case_name is not well-formed XML"
  babel "$case_name" "$out/t.$case_name" > "$out/babel.csv" || fail "gpsbabel: $(cat "$out/babel_err.txt")"
  # KML: the gx:Track points have times; the LineStrings for viewers without gx give the same points untimed
  awk -F, '$1 != 0' "$out/babel.csv" > "$out/timed.csv"
  same "$out/reference.csv" "$out/timed.csv"
  if [ "$case_name" = kml ]; then
    awk -F, '$1 == 0' "$out/babel.csv" > "$out/line.csv"
    same "$out/reference.csv" "$out/line.csv"
    grep -q "<gx:SimpleArrayData name=\"sigma_up_m\">" "$out/t.kml" || fail "no sigma_up_m per epoch"
  else
    grep -q "<fix>3d</fix>" "$out/t.gpx" || fail "no 3d fix"
  fi
  echo "$case_name: $(wc -l < "$out/timed.csv") points as in the track, $(du -k "$out/t.$case_name" | cut -f1) KiB"
  ;;
nmea)
  need gpsbabel gpsbabel
  reference; run nmea
  babel nmea "$out/t.nmea" > "$out/babel.csv" || fail "gpsbabel: $(cat "$out/babel_err.txt")"
  [ ! -s "$out/babel_err.txt" ] || fail "gpsbabel complained: $(cat "$out/babel_err.txt")"
  # gpsbabel keeps the fixes (GGA quality 1 ok, 6 dead reckoning) and drops quality 0 (suspect)
  same "$out/reference.csv" "$out/babel.csv" '^(ok|motion_only)$'
  # corrupted checksums are rejected: the GGA and RMC of the second epoch (lines 4-5, after the ZDA and
  # the first epoch's pair) are dropped, its point is lost, and gpsbabel says why
  awk 'NR==4 || NR==5 {sub(/\*[0-9A-F][0-9A-F]/, (index($0, "*00") ? "*01" : "*00"))} {print}' "$out/t.nmea" > "$out/bad.nmea"
  cmp -s "$out/t.nmea" "$out/bad.nmea" && fail "checksum not corrupted"
  n_good=$(wc -l < "$out/babel.csv"); n_bad=$(babel nmea "$out/bad.nmea" | wc -l)
  grep -qi "checksum" "$out/babel_err.txt" || fail "gpsbabel accepted a bad checksum silently"
  [ "$n_bad" -eq $((n_good - 1)) ] || fail "sentences with a bad checksum were used ($n_bad points, $n_good before)"
  # RTKLIB reads NMEA too: the ZDA in front dates the first GGA, so it has every epoch
  if command -v pos2kml >/dev/null; then pos2kml_same "$out/t.nmea" '^(ok|motion_only)$'; else echo "pos2kml not installed: RTKLIB's NMEA reading not checked"; fi
  echo "nmea: $n_good points as in the track; a corrupted checksum: $n_bad points and '$(head -c 80 "$out/babel_err.txt")'"
  ;;
segments)
  # the GSDC Pixel 5 drive: FGO has no_solution epochs inside the drive; every run of epochs with a
  # position is one gx:Track of the KML and one trkseg of the GPX, as gpsbabel reads them
  need gpsbabel gpsbabel
  [ -f "$pixel5" ] || { echo "SKIP: decompressed Pixel 5 RINEX missing: $pixel5"; exit 77; }
  nav5="$data/gsdc-excerpts/rinex/nav/brdc1180.21n"
  for f in csv kml gpx; do
    "$canyon" run --method FGO --obs "$pixel5" --nav "$nav5" --out "$out/p.$f" 2> "$out/run_$f.txt" || fail "run $f: $(cat "$out/run_$f.txt")"
  done
  runs=$(awk -F, 'NR==1{for(i=1;i<=NF;i++) c[$i]=i; next} {p = $(c["lat_deg"]) != ""; if(p && !prev) n++; prev=p} END{print n+0}' "$out/p.csv")
  [ "$runs" -ge 2 ] || fail "the drive has no gap any more ($runs runs of positioned epochs): pick another input"
  segs=$(gpsbabel -t -i gpx -f "$out/p.gpx" -o gpx -F - | grep -c "<trkseg>")
  [ "$segs" -eq "$runs" ] || fail "GPX: $segs segments, the track has $runs runs of positioned epochs"
  # gpsbabel makes a track of each gx:Track and of each LineString ("NAME (line)")
  trks=$(gpsbabel -t -i kml -f "$out/p.kml" -o gpx -F - | grep -c "<name>FGO</name>")
  [ "$trks" -eq "$runs" ] || fail "KML: $trks gx:Tracks, the track has $runs runs of positioned epochs"
  echo "segments: $runs runs of positioned epochs, $segs GPX segments, $trks KML tracks"
  ;;
*) fail "unknown case $case_name" ;;
esac
echo PASS
