#!/usr/bin/env bash
# Builds canyon's libFuzzer targets (tests/fuzz, clang with ASan + UBSan) and runs each for a given
# time. Usage: scripts/fuzz.sh [seconds-per-target] [target...]   (default 60 s, every target)
#   targets: rinex_obs rinex_nav android_log gsdc_device_gnss csv_readers config
# Environment: BUILD (default build-fuzz), JOBS (make -j, default 2), PARALLEL (targets run at the same
# time, default 1), NICE (default 0), TIMEOUT (libFuzzer -timeout: seconds of wall time one input may take
# before it counts as a hang, default 10; raise it when the fuzzers share the machine with heavy work or
# are paused: the clock runs on while a starved or stopped fuzzer waits, and a 0.2-s input then reads as
# a hang). Each run starts from the committed seed corpus
# (tests/fuzz/corpus/<target>) plus the inputs it grew before, kept in $BUILD/fuzz-corpus/<target>;
# crashing inputs are written to $BUILD/fuzz-artifacts/<target>/ and the script fails. Copy each one to
# tests/fuzz/regressions/<target>/ once the reader is fixed: the ctest test fuzz_replay.<target> replays it.
# The last libFuzzer status line of each target (executions, cov:, ft:, corp:, exec/s) is printed at the
# end, with the CPU time the fuzzer process got.
# BUDGET=cpu makes the seconds a budget of CPU time instead of wall time: the fuzzer runs until its process
# has used that much CPU and is then interrupted (libFuzzer prints its final statistics and exits 72). On
# a shared 2-core machine a niced fuzzer gets far less than one core, so an "hour" of wall time would be
# a fraction of an hour of fuzzing; the CPU budget is the honest measure.
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_PER_TARGET=${1:-60}
shift || true
ALL="rinex_obs rinex_nav android_log gsdc_device_gnss csv_readers config"
TARGETS=${*:-$ALL}
BUILD=${BUILD:-build-fuzz}
JOBS=${JOBS:-2}
PARALLEL=${PARALLEL:-1}
NICE=${NICE:-0}
BUDGET=${BUDGET:-wall}
TIMEOUT=${TIMEOUT:-10}
case $BUDGET in wall|cpu) ;; *) echo "fuzz.sh: BUDGET must be wall or cpu, not '$BUDGET'" >&2; exit 2 ;; esac
# With the kernel's autogroup scheduling (sched_autogroup_enabled = 1, the default on Debian) a nice
# value only ranks processes inside their own session: fuzzers started with setsid still took a third
# of a 2-core machine from a build at nice 0. The session's own autogroup nice fixes that;
# it is set only when this script leads its own session (started with setsid), so that it never
# lowers the priority of the shell it was called from.
if [ "$NICE" -gt 0 ] && [ -w /proc/self/autogroup ] && [ "$(ps -o sid= -p $$ | tr -d ' ')" = "$$" ]; then
  echo "$NICE" > /proc/self/autogroup 2> /dev/null || true
fi

CXX=${CXX:-clang++} CC=${CC:-clang} cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DCANYON_BUILD_FUZZERS=ON \
  -DCANYON_BUILD_TESTS=ON -DCANYON_BUILD_EXAMPLES=OFF -DCANYON_BUILD_BENCHMARKS=OFF > /dev/null
cmake --build "$BUILD" -j"$JOBS" --target $(for t in $TARGETS; do printf 'canyon_fuzz_%s ' "$t"; done) > /dev/null

# Inputs a reader is fed at most (bytes): a RINEX obs header (~2-3 KB) plus a few epochs, a nav
# header plus a few records, a GnssLogger header plus a few dozen rows; CSV files in a few rows.
# Longer inputs exercise no new code and make each execution slower.
max_len() {
  case $1 in
    rinex_obs|android_log) echo 6144 ;;
    rinex_nav|gsdc_device_gnss|csv_readers) echo 4096 ;;
    *) echo 2048 ;;
  esac
}

run_one() {
  local t=$1
  local corpus="$BUILD/fuzz-corpus/$t" art="$BUILD/fuzz-artifacts/$t" log="$BUILD/fuzz-logs/$t.log"
  mkdir -p "$corpus" "$art" "$(dirname "$log")"
  local dict=()
  [ -f "tests/fuzz/$t.dict" ] && dict=(-dict="tests/fuzz/$t.dict")
  local rc=0 wall_limit=$SECONDS_PER_TARGET
  [ "$BUDGET" = cpu ] && wall_limit=$((SECONDS_PER_TARGET * 100))
  local started=$SECONDS
  nice -n "$NICE" "$BUILD/tests/fuzz/canyon_fuzz_$t" "$corpus" "tests/fuzz/corpus/$t" "${dict[@]}" \
    -max_total_time="$wall_limit" -max_len="$(max_len "$t")" -timeout="$TIMEOUT" -rss_limit_mb=2048 \
    -artifact_prefix="$art/" -print_final_stats=1 > "$log" 2>&1 &
  local pid=$! tick cpu=0 interrupted=0
  tick=$(getconf CLK_TCK)
  # Poll the fuzzer's CPU time (utime + stime of /proc/PID/stat, fields 14 and 15).
  while kill -0 "$pid" 2> /dev/null; do
    cpu=$(awk -v t="$tick" '{ printf "%d", ($14 + $15) / t }' "/proc/$pid/stat" 2> /dev/null || echo "$cpu")
    if [ "$BUDGET" = cpu ] && [ "$cpu" -ge "$SECONDS_PER_TARGET" ]; then
      kill -INT "$pid" 2> /dev/null || true
      interrupted=1
      break
    fi
    sleep 5
  done
  wait "$pid" || rc=$?
  # libFuzzer exits 72 when interrupted: that is the CPU budget running out, not a finding.
  if [ "$interrupted" -eq 1 ] && [ "$rc" -eq 72 ]; then rc=0; fi
  echo "cpu_s=$cpu wall_s=$((SECONDS - started)) nice=$NICE budget=$BUDGET timeout=$TIMEOUT" >> "$log"
  local last
  last=$(grep -E '^#[0-9]+' "$log" | tail -n 1 || true)
  local execs
  execs=$(grep -E '^stat::number_of_executed_units' "$log" | awk '{print $2}' || true)
  if [ "$rc" -ne 0 ]; then
    echo "FAIL  $t (exit $rc after ${SECONDS_PER_TARGET}s budget): $(grep -m1 -E 'ERROR|violated|Timeout|leak' "$log" || true)"
    echo "      log $log; artifacts in $art"
    return 1
  fi
  echo "ok    $t ${SECONDS_PER_TARGET}s ($BUDGET) $(grep -E '^cpu_s=' "$log" | tail -n 1) executions=${execs:-?} last: $last"
}

status=0
pids=()
for t in $TARGETS; do
  run_one "$t" &
  pids+=($!)
  if [ "${#pids[@]}" -ge "$PARALLEL" ]; then
    wait "${pids[0]}" || status=1
    pids=("${pids[@]:1}")
  fi
done
for p in "${pids[@]}"; do wait "$p" || status=1; done
exit $status
