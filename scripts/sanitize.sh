#!/usr/bin/env bash
# The whole test suite under AddressSanitizer + UndefinedBehaviorSanitizer (CANYON_SANITIZE=ON): every
# test executable and the `canyon` tool (the tool tests run the sanitized binary); no benchmarks and
# no example programs (they call the same library code as the tool tests; scripts/test.sh runs them). Any
# sanitizer report fails the test that triggered it (-fno-sanitize-recover, halt_on_error). Then,
# unless FUZZ_SECONDS=0, a short smoke run of every libFuzzer target (scripts/fuzz.sh, clang).
# Called by .ci/run after scripts/test.sh. Environment: BUILD (default build-asan), SANITIZE_CXX
# (default clang++ when installed, else g++), SANITIZE_TARGETS (default all; or a list of test
# executables, e.g. "core_test solver_test", which then run directly with the fuzz replays),
# FUZZ_SECONDS (per target, default 0: no fuzzing), FUZZ_BUILD (default build-fuzz).
# clang by default: the same sanitized -O1 -g1 translation unit costs about 0.6 times the CPU under
# clang 14 that it does under GCC 12 (tests/methods/ekf_test.cpp: 33.1 s against 52.5 s, measured
# with each build's compile command), which is what keeps the whole suite inside CI's
# budget. -O1 -g1 (line tables): enough for the reports' stack traces; -O3 compiles much longer for
# little gain in run time. No -Werror here (warnings are judged in the normal build, scripts/test.sh):
# with -fsanitize, GCC 12 gives false maybe-uninitialized warnings on std::optional<Eigen::Vector3d>.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${BUILD:-build-asan}
FUZZ_SECONDS=${FUZZ_SECONDS:-0}
if [ -z "${SANITIZE_CXX:-}" ]; then
  if command -v clang++ > /dev/null; then SANITIZE_CXX=clang++; else SANITIZE_CXX=g++; fi
fi
case $SANITIZE_CXX in *clang*) SANITIZE_CC=clang ;; *) SANITIZE_CC=gcc ;; esac
TARGETS=${SANITIZE_TARGETS:-all}
if [ -f "$BUILD/CMakeCache.txt" ] && ! grep -q "^CMAKE_CXX_COMPILER:.*$(command -v "$SANITIZE_CXX")\$" "$BUILD/CMakeCache.txt"; then
  echo "sanitize: $BUILD was configured with another compiler than $SANITIZE_CXX; remove it or set BUILD" >&2
  exit 2
fi
# Ninja for a new build folder: it builds the named targets side by side, where the Makefile
# generator's top level (.NOTPARALLEL) builds one target after the other, each on one core (every
# test executable is one unity translation unit). An existing folder keeps its generator.
generator=()
if [ ! -f "$BUILD/CMakeCache.txt" ] && command -v ninja > /dev/null; then generator=(-G Ninja); fi
CXX=$SANITIZE_CXX CC=$SANITIZE_CC cmake "${generator[@]}" -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=Release \
      -DCMAKE_CXX_FLAGS_RELEASE="-O1 -g1 -DNDEBUG" -DCANYON_SANITIZE=ON -DCANYON_WARNINGS_AS_ERRORS=OFF \
      -DCANYON_BUILD_TESTS=ON -DCANYON_BUILD_EXAMPLES=ON -DCANYON_BUILD_EXAMPLE_PROGRAMS=OFF \
      -DCANYON_BUILD_BENCHMARKS=OFF > /dev/null
echo "sanitize: $SANITIZE_CXX, targets: $TARGETS"
start=$SECONDS
if [ "$TARGETS" = all ]; then
  cmake --build "$BUILD" -j2
else
  fuzz=$(sed -n 's/^set(CANYON_FUZZ_TARGETS \(.*\))$/\1/p' tests/fuzz/CMakeLists.txt)
  replay=""
  for t in $fuzz; do replay="$replay fuzz_replay_$t"; done
  # shellcheck disable=SC2086
  cmake --build "$BUILD" -j2 --target $TARGETS $replay
fi
echo "sanitize: build $((SECONDS - start)) s"
start=$SECONDS
# detect_stack_use_after_return is off by default: it makes the tests 1.5 times slower (tool.run_outputs
# 15.7 s with it, 10.1 s without, same load), which CI's budget cannot spare. Use after scope
# (clang's default) stays on; ASAN_OPTIONS=...:detect_stack_use_after_return=1 adds the check locally.
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:halt_on_error=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=0}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
if [ "$TARGETS" = all ]; then
  ctest --test-dir "$BUILD" --output-on-failure -j2 --timeout 900
else
  for t in $TARGETS; do
    exe=$(find "$(cd "$BUILD" && pwd)/tests" -type f -name "$t" -perm -u+x | head -1)
    [ -n "$exe" ] || { echo "sanitize: $t was not built"; exit 1; }
    (cd "$(dirname "$exe")" && "$exe" --gtest_brief=1) || { echo "sanitize: $t failed under ASan + UBSan"; exit 1; }
  done
  ctest --test-dir "$BUILD" --output-on-failure -j2 --timeout 900 -R '^fuzz_replay\.'
fi
echo "sanitize: the tests ($TARGETS) passed under ASan + UBSan (run $((SECONDS - start)) s)"

if [ "$FUZZ_SECONDS" -gt 0 ]; then
  if command -v clang++ > /dev/null; then
    BUILD=${FUZZ_BUILD:-build-fuzz} PARALLEL=2 bash scripts/fuzz.sh "$FUZZ_SECONDS"
  else
    echo "sanitize: no clang++, fuzz smoke run skipped"
  fi
fi
