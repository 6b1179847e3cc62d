#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Runs canyon's benchmarks and writes every table of docs/benchmarks.md into its generated blocks
# (scripts/fill-doc.sh): batch solve beside Ceres at each size, one LM iteration per linear backend,
# the factorisation phases, the streaming smoothers' update times, the readers and satellite states,
# a one-hour walk end to end (time and peak memory) and the compile cost of one translation unit.
#   scripts/bench.sh [--quick]      (--quick: one repetition instead of five, for a smoke run)
#   scripts/bench.sh --tables       (only rewrite the tables from the last run's files in OUT)
# Builds in ${BUILD:-build-bench}/ (Release, benchmarks on); raw Google Benchmark JSON and the
# fragments in ${OUT:-out/bench}/. Figures are medians of the repetitions; run it on an otherwise idle
# machine (the machine line of the document is written from /proc/cpuinfo and nproc).
set -euo pipefail
cd "$(dirname "$0")/.."
REPS=5
TABLES_ONLY=0
[[ ${1:-} == --quick ]] && REPS=1
[[ ${1:-} == --tables ]] && TABLES_ONLY=1
BUILD=${BUILD:-build-bench}
OUT=${OUT:-out/bench}
FRAG=$OUT/fragments
mkdir -p "$OUT" "$FRAG"
[[ -f $BUILD/CMakeCache.txt ]] ||
  cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DCANYON_BUILD_BENCHMARKS=ON -DCANYON_BUILD_TESTS=OFF \
        -DCANYON_BUILD_EXAMPLES=ON > /dev/null
[[ $TABLES_ONLY == 1 ]] || cmake --build "$BUILD" -j2 --target canyon_bench canyon_tool > /dev/null
BENCH=$BUILD/benchmarks/canyon_bench
CANYON=$BUILD/examples/canyon

run() {  # name, filter: canyon_bench -> OUT/name.json
  if [[ $TABLES_ONLY == 1 ]]; then [[ -s $OUT/$1.json ]] || { echo "bench: no $OUT/$1.json to reuse" >&2; exit 1; }; return; fi
  "$BENCH" --benchmark_filter="$2" --benchmark_repetitions="$REPS" --benchmark_report_aggregates_only=true \
    --benchmark_out="$OUT/$1.json" --benchmark_out_format=json > /dev/null 2> "$OUT/$1.log"
}
# median row of a benchmark: jq over the aggregates (run_name without the aggregate suffix)
median() {  # json, run_name, field
  jq -r --arg n "$2" --arg f "$3" \
    '[.benchmarks[] | select(.run_name == $n and (.aggregate_name // "median") == "median")][0][$f] // empty' "$1"
}
ms() { awk -v t="$1" -v u="$2" 'BEGIN { if (t == "") { print "—"; exit }
  f = (u == "ns") ? 1e-6 : (u == "us") ? 1e-3 : (u == "s") ? 1e3 : 1; v = t * f
  if (v >= 1000) printf "%.2f s", v / 1000; else printf "%.3g ms", v }'; }

{
  echo "Machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//'), $(gcc --version | head -1)," \
       "CMake Release, $( (dpkg-query -W -f='SuiteSparse ${Version}' libsuitesparse-dev 2>/dev/null) || echo 'SuiteSparse'), " \
       "$( (dpkg-query -W -f='Ceres ${Version}' libceres-dev 2>/dev/null) || echo 'no Ceres'). Medians of $REPS repetitions."
} > "$FRAG/bench-machine.md"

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

bash scripts/fill-doc.sh docs/benchmarks.md "$FRAG"
echo "bench: fragments in $FRAG, docs/benchmarks.md updated"
