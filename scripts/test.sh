#!/usr/bin/env bash
# canyon's test command: installs the dependencies, builds everything with -Wall -Wextra -Wpedantic,
# runs the test suite through ctest, then checks that a downstream project builds against the
# installed package (find_package) and against the source tree (add_subdirectory).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
BUILD=${BUILD:-build}
cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DCANYON_BUILD_TESTS=ON -DCANYON_BUILD_EXAMPLES=ON \
      -DCANYON_BUILD_BENCHMARKS=ON
start=$SECONDS
cmake --build "$BUILD" -j2
echo "test: build $((SECONDS - start)) s"
start=$SECONDS
ctest --test-dir "$BUILD" --output-on-failure -j2 --timeout 900
echo "test: ctest $((SECONDS - start)) s"
start=$SECONDS

# Downstream use: install to a prefix and build a consumer with find_package(canyon).
PREFIX=$(mktemp -d)
cmake --install "$BUILD" --prefix "$PREFIX" > /dev/null
downstream() {  # <build dir> <cmake arguments...>: configure, build and run the consumer
  local dir=$1
  shift
  cmake -S tests/downstream -B "$dir" "$@" > /dev/null && cmake --build "$dir" > /dev/null && "$dir/canyon_downstream"
}
# ... and with add_subdirectory of the source tree. Each consumer is one translation unit: the two
# are built side by side, one per core.
downstream "$BUILD/downstream-installed" -DCMAKE_PREFIX_PATH="$PREFIX" &
installed=$!
downstream "$BUILD/downstream-subdir" -DCANYON_SOURCE_DIR="$PWD" &
subdir=$!
wait "$installed"
wait "$subdir"
rm -rf "$PREFIX"
echo "downstream: find_package and add_subdirectory builds passed ($((SECONDS - start)) s)"
