#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Runs canyon's benchmarks and writes every table of docs/benchmarks.md into its generated blocks
# (scripts/fill-doc.sh): batch solve beside Ceres at each size (the chain; the realistic GNSS graphs:
# a simulated dense-urban walk and the smartLoc drive, with canyon's setup share), one LM iteration
# per linear backend, the factorisation phases, the streaming smoothers' update times, the readers
# and satellite states, a one-hour walk end to end (time and peak memory) and the compile cost of
# one translation unit.
#   scripts/bench.sh [--quick]      (--quick: one repetition instead of five, for a smoke run)
#   scripts/bench.sh --tables       (only rewrite the tables from the last run's files in OUT)
#   scripts/bench.sh [--quick] --only SECTION...   (only these tables: solve solve-gnss threads backends
#                                   smoothers smoothers-gnss frontend walk1h compile; the machine line is kept)
# REPS=N overrides the number of repetitions.
# Builds in ${BUILD:-build-bench}/ (Release, benchmarks on); raw Google Benchmark JSON and the
# fragments in ${OUT:-out/bench}/. Figures are medians of the repetitions; run it on an otherwise idle
# machine (the machine line of the document is written from /proc/cpuinfo and nproc).
set -euo pipefail
cd "$(dirname "$0")/.."
REPS=${REPS:-5}
TABLES_ONLY=0
ONLY=()
while (($#)); do
  case $1 in
    --quick) REPS=1 ;;
    --tables) TABLES_ONLY=1 ;;
    --only) shift; while (($#)) && [[ $1 != --* ]]; do ONLY+=("$1"); shift; done; continue ;;
    *) echo "bench: unknown argument '$1' (--quick, --tables, --only SECTION...)" >&2; exit 2 ;;
  esac
  shift
done
want() {  # section: run it unless --only names others
  ((${#ONLY[@]} == 0)) && return 0
  local s; for s in "${ONLY[@]}"; do [[ $s == "$1" ]] && return 0; done; return 1
}
BUILD=${BUILD:-build-bench}
OUT=${OUT:-out/bench}
FRAG=$OUT/fragments
mkdir -p "$OUT" "$FRAG"
[[ -f $BUILD/CMakeCache.txt ]] ||
  cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DCANYON_BUILD_BENCHMARKS=ON -DCANYON_BUILD_TESTS=OFF \
        -DCANYON_BUILD_EXAMPLES=ON > /dev/null
targets=()  # what the wanted sections run (the compile section compiles its own files)
for section in solve solve-gnss threads backends smoothers smoothers-gnss frontend; do
  want "$section" && { targets+=(canyon_bench); break; }
done
want walk1h && targets+=(canyon_tool)
[[ $TABLES_ONLY == 1 || ${#targets[@]} == 0 ]] || cmake --build "$BUILD" -j2 --target "${targets[@]}" > /dev/null
BENCH=$BUILD/benchmarks/canyon_bench
CANYON=$BUILD/examples/canyon

run() {  # name, filter: canyon_bench -> OUT/name.json (and the machine's load in OUT/name.load)
  if [[ $TABLES_ONLY == 1 ]]; then [[ -s $OUT/$1.json ]] || { echo "bench: no $OUT/$1.json to reuse" >&2; exit 1; }; return; fi
  echo "$REPS repetitions; $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg) at the start" > "$OUT/$1.load"
  "$BENCH" --benchmark_filter="$2" --benchmark_repetitions="$REPS" --benchmark_report_aggregates_only=true \
    --benchmark_out="$OUT/$1.json" --benchmark_out_format=json > /dev/null 2> "$OUT/$1.log"
}
# median row of a benchmark: jq over the aggregates (run_name without the aggregate suffix)
median() {  # json, run_name, field
  jq -r --arg n "$2" --arg f "$3" \
    '[.benchmarks[] | select(.run_name == $n and (.aggregate_name // "median") == "median")][0][$f] // empty' "$1"
}
ratio() { awk -v a="$1" -v b="$2" 'BEGIN { if (a > 0 && b > 0) printf "%.1f×", b / a; else print "—" }'; }  # canyon, Ceres
ms() { awk -v t="$1" -v u="$2" 'BEGIN { if (t == "") { print "—"; exit }
  f = (u == "ns") ? 1e-6 : (u == "us") ? 1e-3 : (u == "s") ? 1e3 : 1; v = t * f
  if (v >= 1000) printf "%.2f s", v / 1000; else printf "%.3g ms", v }'; }

want machine && {
  echo "Machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//'), $(gcc --version | head -1)," \
       "CMake Release, $( (dpkg-query -W -f='SuiteSparse ${Version}' libsuitesparse-dev 2>/dev/null) || echo 'SuiteSparse'), " \
       "$( (dpkg-query -W -f='Ceres ${Version}' libceres-dev 2>/dev/null) || echo 'no Ceres'). Medians of $REPS repetitions."
} > "$FRAG/bench-machine.md"

if want solve; then
echo "bench: batch solve beside Ceres"
run solve '^(canyon_solve|ceres_solve)/(1000|3600|10000|100000)(/iterations:1)?$'
{
  echo "| epochs | canyon LM | LM iterations | Ceres | Ceres iterations | Ceres / canyon | final cost canyon / Ceres |"
  echo "|---|---|---|---|---|---|---|"
  for n in 1000 3600 10000 100000; do
    c=canyon_solve/$n p=ceres_solve/$n
    [[ $n == 100000 ]] && { c+=/iterations:1; p+=/iterations:1; }
    ct=$(median "$OUT/solve.json" "$c" real_time) pt=$(median "$OUT/solve.json" "$p" real_time)
    u=$(median "$OUT/solve.json" "$c" time_unit)
    ratio=$(awk -v a="$ct" -v b="$pt" 'BEGIN { if (a > 0 && b > 0) printf "%.1f×", b / a; else print "—" }')
    printf "| %s | %s | %s | %s | %s | %s | %.0f / %.0f |\n" "$n" \
      "$(ms "$ct" "$u")" "$(median "$OUT/solve.json" "$c" iterations)" "$(ms "$pt" "$u")" \
      "$(median "$OUT/solve.json" "$p" iterations)" "$ratio" \
      "$(median "$OUT/solve.json" "$c" final_cost)" "$(median "$OUT/solve.json" "$p" final_cost)"
  done
} > "$FRAG/bench-solve.md"
fi

if want solve-gnss; then
echo "bench: batch solve of the realistic GNSS graphs beside Ceres"
run solve-gnss '^(canyon|ceres)_solve_(gnss/(600|3600|36000)|smartloc)(/iterations:1)?$'
{
  j=$OUT/solve-gnss.json
  echo "| problem | epochs | factors | pseudoranges per epoch | NLOS | canyon LM | LM iterations | Ceres | Ceres iterations | Ceres / canyon | Ceres / canyon, CPU time | final cost canyon / Ceres | canyon setup share |"
  echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|"
  for n in gnss/600 gnss/3600 gnss/36000 smartloc; do
    c=canyon_solve_$n p=ceres_solve_$n
    [[ $n == gnss/36000 ]] && { c+=/iterations:1; p+=/iterations:1; }
    ct=$(median "$j" "$c" real_time) pt=$(median "$j" "$p" real_time) u=$(median "$j" "$c" time_unit)
    cc=$(median "$j" "$c" cpu_time) pc=$(median "$j" "$p" cpu_time)
    [[ -n $ct ]] || continue
    nlos=$(median "$j" "$c" nlos_fraction)
    printf "| %s | %s | %s | %.1f | %s | %s | %s | %s | %s | %s | %s | %.1f / %.1f | %s |\n" \
      "$([[ $n == smartloc ]] && echo "smartLoc Berlin drive" || echo "dense-urban walk")" \
      "$(median "$j" "$c" epochs)" "$(median "$j" "$c" factors)" "$(median "$j" "$c" satellites_per_epoch)" \
      "$([[ -n $nlos ]] && awk -v f="$nlos" 'BEGIN { printf "%.0f %%", 100 * f }' || echo "—")" \
      "$(ms "$ct" "$u")" "$(median "$j" "$c" iterations)" "$(ms "$pt" "$u")" "$(median "$j" "$p" iterations)" \
      "$(ratio "$ct" "$pt")" "$(ratio "$cc" "$pc")" "$(median "$j" "$c" final_cost)" "$(median "$j" "$p" final_cost)" \
      "$(awk -v f="$(median "$j" "$c" setup_share)" 'BEGIN { printf "%.0f %%", 100 * f }')"
  done
  echo
  echo "Medians over $(cat "$OUT/solve-gnss.load") (36 000 epochs: one solve per repetition)."
} > "$FRAG/bench-solve-gnss.md"
fi

if want threads; then
echo "bench: assembly with 1, 2 and 4 threads"
run threads '^assembly_gnss_threads/[0-9]+/3600/real_time$'
{
  j=$OUT/threads.json
  one=$(median "$j" "assembly_gnss_threads/1/3600/real_time" real_time)
  echo "| threads | assembly of the 3 600-epoch graph (wall) | CPU time | speed-up |"
  echo "|---|---|---|---|"
  for t in 1 2 4; do
    n="assembly_gnss_threads/$t/3600/real_time"
    w=$(median "$j" "$n" real_time) c=$(median "$j" "$n" cpu_time) u=$(median "$j" "$n" time_unit)
    [[ -n $w ]] || continue
    printf "| %s | %s | %s | %s |\n" "$t" "$(ms "$w" "$u")" "$(ms "$c" "$u")" "$(ratio "$w" "$one")"
  done
  echo
  echo "Medians over $(cat "$OUT/threads.load"); the CPU time is the calling thread's."
} > "$FRAG/bench-threads.md"
fi

if want backends; then
echo "bench: linear backends"
backends=(block_cholesky cholmod cholmod_simplicial cholmod_supernodal cholmod_supernodal_metis eigen_ldlt)
run backends "^(lm_iteration|numeric|solve|symbolic)/($(IFS='|'; echo "${backends[*]}"))/3600(/manual_time)?\$"
{
  echo "| backend (3 600 epochs) | LM iteration | allocations per iteration | numeric factorisation | solve | symbolic analysis | nnz(L) |"
  echo "|---|---|---|---|---|---|---|"
  for b in "${backends[@]}"; do
    j=$OUT/backends.json
    printf "| %s | %s | %s | %s | %s | %s | %s |\n" "$b" \
      "$(ms "$(median "$j" "lm_iteration/$b/3600/manual_time" real_time)" "$(median "$j" "lm_iteration/$b/3600/manual_time" time_unit)")" \
      "$(median "$j" "lm_iteration/$b/3600/manual_time" allocs_per_iter)" \
      "$(ms "$(median "$j" "numeric/$b/3600" real_time)" "$(median "$j" "numeric/$b/3600" time_unit)")" \
      "$(ms "$(median "$j" "solve/$b/3600" real_time)" "$(median "$j" "solve/$b/3600" time_unit)")" \
      "$(ms "$(median "$j" "symbolic/$b/3600" real_time)" "$(median "$j" "symbolic/$b/3600" time_unit)")" \
      "$(median "$j" "numeric/$b/3600" nnz_L)"
  done
} > "$FRAG/bench-backends.md"
fi

if want smoothers; then
echo "bench: streaming smoothers"
run smoothers '^smoother_update/(incremental|fixed_lag)/(1000|10000|100000)/'
{
  echo "| smoother | epochs in the stream | update median | p95 | p99 | max | allocations per update | peak RSS |"
  echo "|---|---|---|---|---|---|---|---|"
  for s in incremental fixed_lag; do
    for n in 1000 10000 100000; do
      r=smoother_update/$s/$n/iterations:1/manual_time j=$OUT/smoothers.json
      [[ -n $(median "$j" "$r" median_us) ]] || continue
      printf "| %s | %s | %.1f µs | %.1f µs | %.1f µs | %.0f µs | %s | %.0f MB |\n" "$s" "$n" \
        "$(median "$j" "$r" median_us)" "$(median "$j" "$r" p95_us)" "$(median "$j" "$r" p99_us)" \
        "$(median "$j" "$r" max_us)" "$(median "$j" "$r" allocs_per_update)" "$(median "$j" "$r" rss_mb)"
    done
  done
} > "$FRAG/bench-smoothers.md"
fi

if want smoothers-gnss; then
echo "bench: streaming smoothers on the realistic GNSS graph"
run smoothers-gnss '^smoother_gnss(_thresholds)?/(incremental|fixed_lag)/(3600|36000)(/[0-9]+)?/'
{
  echo "| smoother | epochs | thresholds | update median | p95 | p99 | max | last 100: median | last 100: max | cost above batch, no finish() | after finish() | finish() | reserve() |"
  echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|"
  for v in incremental/3600 incremental/36000 fixed_lag/3600 fixed_lag/36000 thresholds/300 thresholds/100 \
           thresholds/30 thresholds/10; do
    s=${v%%/*} n=${v#*/} scale=1
    [[ $s == thresholds ]] && { scale=$(awk -v p="$n" 'BEGIN { print p / 1000 }'); s=incremental n=3600; }
    r=smoother_gnss/$s/$n/iterations:1/manual_time
    [[ $v == thresholds/* ]] && r=smoother_gnss_thresholds/incremental/3600/${v#*/}/iterations:1/manual_time
    j=$OUT/smoothers-gnss.json
    {
      [[ -n $(median "$j" "$r" median_us) ]] || continue
      gap=$(median "$j" "$r" cost_gap_pct) fgap=$(median "$j" "$r" finish_gap_pct) fms=$(median "$j" "$r" finish_ms)
      rms=$(median "$j" "$r" reserve_ms)
      printf "| %s | %s | × %s | %.1f µs | %.1f µs | %.1f µs | %.0f µs | %.1f µs | %.0f µs | %s | %s | %s | %s |\n" "$s" "$n" "$scale" \
        "$(median "$j" "$r" median_us)" "$(median "$j" "$r" p95_us)" "$(median "$j" "$r" p99_us)" \
        "$(median "$j" "$r" max_us)" "$(median "$j" "$r" last100_median_us)" "$(median "$j" "$r" last100_max_us)" \
        "$([[ -n $gap ]] && awk -v g="$gap" 'BEGIN { printf "%.4f %%", g }' || echo "—")" \
        "$([[ -n $fgap ]] && awk -v g="$fgap" 'BEGIN { printf "%.5f %%", g }' || echo "—")" \
        "$([[ -n $fms ]] && awk -v g="$fms" 'BEGIN { printf "%.0f ms", g }' || echo "—")" \
        "$([[ -n $rms ]] && awk -v g="$rms" 'BEGIN { printf "%.0f ms", g }' || echo "—")"
    }
  done
  echo
  echo "One stream per repetition; medians over $(cat "$OUT/smoothers-gnss.load")."
} > "$FRAG/bench-smoothers-gnss.md"
fi

if want frontend; then
echo "bench: front end"
run frontend '^(rinex_obs_read|satellite_states)/'
{
  echo "| benchmark | what | time |"
  echo "|---|---|---|"
  j=$OUT/frontend.json
  for r in rinex_obs_read/pixel5 rinex_obs_read/1h satellite_states/1h; do
    what=$(jq -r --arg n "$r" '[.benchmarks[] | select(.run_name == $n)][0] | [
        (if .measurements then "\(.measurements) measurements" else empty end),
        (if .MB then "\(.MB * 10 | round / 10) MB" else empty end),
        (if .states then "\(.states) states" else empty end),
        (if .satellites then "\(.satellites) satellites" else empty end)] | join(", ")' "$j")
    echo "| $r | $what | $(ms "$(median "$j" "$r" real_time)" "$(median "$j" "$r" time_unit)") |"
  done
} > "$FRAG/bench-frontend.md"
fi

if want walk1h; then
echo "bench: a one-hour walk end to end"
[[ $TABLES_ONLY == 1 ]] || "$CANYON" simulate --preset dense-urban --nav data/nagoya-septentrio-static/base.nav --out "$OUT/walk1h" \
  --duration 3600 --seed 7 > /dev/null
[[ $TABLES_ONLY == 1 ]] || /usr/bin/time -v "$CANYON" run --method FGO-PDR-CV-SMM --log "$OUT/walk1h/gnss_log.txt" \
  --nav data/nagoya-septentrio-static/base.nav --out "$OUT/walk1h/track.csv" > "$OUT/walk1h.log" 2> "$OUT/walk1h.time"
{
  echo "| run | wall | CPU (user + system) | peak RSS |"
  echo "|---|---|---|---|"
  awk -F': ' '/Elapsed \(wall/ { w = $2 } /User time/ { u = $2 } /System time/ { s = $2 }
              /Maximum resident/ { r = $2 }
              END { printf "| canyon run --method FGO-PDR-CV-SMM, 3 601 epochs | %s | %.2f s | %.0f MB |\n", w, u + s, r / 1024 }' \
    "$OUT/walk1h.time"
} > "$FRAG/bench-walk1h.md"
fi

if want compile; then
echo "bench: compile cost of one translation unit"
[[ $TABLES_ONLY == 1 ]] || {
  echo "| translation unit | CPU (user + system) | peak RSS |"
  echo "|---|---|---|"
  flags=(-std=c++17 -O2 -DNDEBUG -Iinclude -I/usr/include/eigen3 -I/usr/include/suitesparse -fsyntax-only)
  for tu in examples/*.cpp; do
    [[ $tu == examples/canyon_tool.cpp ]] && continue
    /usr/bin/time -v g++ "${flags[@]/-fsyntax-only/-c}" -o /dev/null "$tu" 2> "$OUT/compile.time" > /dev/null || continue
    awk -F': ' -v tu="$tu" '/User time/ { u = $2 } /System time/ { s = $2 } /Maximum resident/ { r = $2 }
         END { printf "| %s (-O2, object) | %.1f s | %.0f MB |\n", tu, u + s, r / 1024 }' "$OUT/compile.time"
  done
  echo '#include <canyon/canyon.hpp>' > "$OUT/umbrella.cpp"
  /usr/bin/time -v g++ "${flags[@]}" "$OUT/umbrella.cpp" 2> "$OUT/compile.time" > /dev/null
  awk -F': ' '/User time/ { u = $2 } /System time/ { s = $2 } /Maximum resident/ { r = $2 }
       END { printf "| #include <canyon/canyon.hpp> alone (-fsyntax-only) | %.1f s | %.0f MB |\n", u + s, r / 1024 }' \
    "$OUT/compile.time"
} > "$FRAG/bench-compile.md"
fi

bash scripts/fill-doc.sh docs/benchmarks.md "$FRAG"
echo "bench: fragments in $FRAG, docs/benchmarks.md updated"
