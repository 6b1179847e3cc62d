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
cmake -S tests/downstream -B "$BUILD/downstream-installed" -DCMAKE_PREFIX_PATH="$PREFIX" > /dev/null
cmake --build "$BUILD/downstream-installed" -j2 > /dev/null
"$BUILD/downstream-installed/canyon_downstream"
# ... and with add_subdirectory of the source tree.
cmake -S tests/downstream -B "$BUILD/downstream-subdir" -DCANYON_SOURCE_DIR="$PWD" > /dev/null
cmake --build "$BUILD/downstream-subdir" -j2 > /dev/null
"$BUILD/downstream-subdir/canyon_downstream"
rm -rf "$PREFIX"
echo "downstream: find_package and add_subdirectory builds passed ($((SECONDS - start)) s)"
