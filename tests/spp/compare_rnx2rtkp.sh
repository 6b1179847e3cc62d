#!/bin/sh
# SPDX-License-Identifier: MIT
# canyon's SPP side by side with RTKLIB's rnx2rtkp on every bundled SPP dataset, same observation and
# navigation files, comparable settings (tests/spp/rnx2rtkp_spp.conf; RAIM FDE run both off and on).
#   tests/spp/compare_rnx2rtkp.sh [build-dir]   (default build-spp; needs its spp_compare target)
# Writes the rnx2rtkp solutions to <build-dir>/tests/spp/rnx2rtkp/ and prints one line per solver and
# dataset (the figures of docs/results.md). Exits 0 without comparing if rnx2rtkp is absent.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
build=${1:-$root/build-spp}
case $build in /*) ;; *) build=$root/$build ;; esac
tool=$build/tests/spp/spp_compare
data=$root/data
xz=$build/tests/data
out=$build/tests/spp/rnx2rtkp
conf=$here/rnx2rtkp_spp.conf
if ! command -v rnx2rtkp >/dev/null 2>&1; then
  echo "rnx2rtkp not found (apt-get install -y rtklib): skipping the comparison"
  exit 0
fi
[ -x "$tool" ] || { echo "build $tool first: cmake --build $build --target spp_compare"; exit 1; }
mkdir -p "$out"
# RAIM FDE variant; and, for RINEX 2 files without S1 (no C/N0: RTKLIB then sees 0 dB-Hz and its
# SNR mask rejects everything, whereas canyon lets an unknown C/N0 pass), the SNR mask off.
sed 's/^pos1-posopt5 .*/pos1-posopt5       =on/' "$conf" > "$out/raim.conf"
sed 's/^pos1-snrmask_r .*/pos1-snrmask_r     =off/' "$conf" > "$out/nosnr.conf"
sed 's/^pos1-snrmask_r .*/pos1-snrmask_r     =off/' "$out/raim.conf" > "$out/nosnr.raim.conf"

run() {  # name obs nav...   (variable cfg: "" or "nosnr.")
  name=$1; obs=$2; shift 2
  c=$conf; [ -n "${cfg:-}" ] && c=$out/${cfg}conf
  rnx2rtkp -k "$c" -o "$out/$name.pos" "$obs" "$@" 2>/dev/null
  rnx2rtkp -k "$out/${cfg:-}raim.conf" -o "$out/$name.raim.pos" "$obs" "$@" 2>/dev/null
  echo "== $name"
  echo "rnx2rtkp -k $c -o $name.pos $obs $*" | sed "s|$root/||g; s|$build/|<build>/|g"
  "$tool" "$name" --pos "$out/$name.pos" --csv "$out/$name.canyon.csv"
  echo "  with RAIM FDE (pos1-posopt5=on):"; "$tool" "$name" --pos "$out/$name.raim.pos" | grep "rnx2rtkp"
}

run nagoya-septentrio-static "$xz/rover.obs" "$data/nagoya-septentrio-static/base.nav"
p=$data/polyu-ublox-static/COM6___9600_250916_020025_blockz
run polyu-ublox-static "$p.obs" "$p.nav"
cfg=nosnr. run geonet-0759 "$data/rtklib-testdata/07590920.05o" "$data/rtklib-testdata/07590920.05n"
cfg=nosnr. run geonet-3040 "$data/rtklib-testdata/30400920.05o" "$data/rtklib-testdata/30400920.05n"
# Android logs: rnx2rtkp reads RINEX only; spp_compare writes the log's observations as RINEX 3.03.
"$tool" google-demo-2016-06-30 --write-rinex "$out/google-demo-2016-06-30.obs"
run google-demo-2016-06-30 "$out/google-demo-2016-06-30.obs" "$data/google-demo-logs/hour1820.16n"
"$tool" google-demo-2016-08-22 --write-rinex "$out/google-demo-2016-08-22.obs"
run google-demo-2016-08-22 "$out/google-demo-2016-08-22.obs" "$data/google-demo-logs/hour2350.16n"
run gsdc2021-pixel5-mtv "$xz/Pixel5_GnssLog.21o" "$data/gsdc-excerpts/rinex/nav/brdc1180.21n"
