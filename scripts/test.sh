#!/usr/bin/env bash
# canyon's test command: installs the dependencies, builds everything with -Wall -Wextra -Wpedantic,
# runs the test suite through ctest (the examples and the Python module's pytest suite, tests/python,
# included), then checks that downstream projects build against the installed package (find_package,
# whole or by components) and against the source tree (add_subdirectory), and that the installed
# Python package imports. The module is built for Debian's interpreter (/usr/bin/python3, which has
# numpy and pytest), whatever `python3` is first on PATH.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
BUILD=${BUILD:-build}
cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DCANYON_BUILD_TESTS=ON -DCANYON_BUILD_EXAMPLES=ON \
      -DCANYON_BUILD_BENCHMARKS=ON -DCANYON_BUILD_PYTHON=ON -DPython3_EXECUTABLE="${PYTHON:-/usr/bin/python3}"
start=$SECONDS
cmake --build "$BUILD" -j2
echo "test: build $((SECONDS - start)) s"
start=$SECONDS
ctest --test-dir "$BUILD" --output-on-failure -j2 --timeout 900
echo "test: ctest $((SECONDS - start)) s"
start=$SECONDS

# Downstream use: install to a prefix and build consumers with find_package(canyon), and with
# add_subdirectory of the source tree. The aggregate consumer (tests/downstream) links canyon::canyon;
# installed, it links SuiteSparse statically (CHOLMOD_USE_STATIC_LIBS) to check that the CHOLMOD
# target carries all its libraries. The components consumer (tests/downstream/components) takes
# gnss and io alone with CHOLMOD, Threads and nlohmann-json unfindable. Two builds at a time, one
# per core.
PREFIX=$(mktemp -d)
cmake --install "$BUILD" --prefix "$PREFIX" > /dev/null
consumer() {  # <source dir> <build dir> <cmake arguments...>: configure and build a consumer
  local src=$1 dir=$2
  shift 2
  cmake -S "$src" -B "$dir" "$@" > /dev/null && cmake --build "$dir" > /dev/null
}
aggregate() {  # <build dir> <cmake arguments...>
  consumer tests/downstream "$@" && "$1/canyon_downstream"
}
components() {  # <build dir> <cmake arguments...>
  consumer tests/downstream/components "$@" && "$1/canyon_downstream_gnss" &&
    "$1/canyon_downstream_io" data/google-demo-logs/hour2350.16n
}
aggregate "$BUILD/downstream-installed" -DCMAKE_PREFIX_PATH="$PREFIX" -DCHOLMOD_USE_STATIC_LIBS=ON &
installed=$!
aggregate "$BUILD/downstream-subdir" -DCANYON_SOURCE_DIR="$PWD" &
subdir=$!
wait "$installed"
wait "$subdir"
components "$BUILD/downstream-components-installed" -DCMAKE_PREFIX_PATH="$PREFIX" &
installed=$!
components "$BUILD/downstream-components-subdir" -DCANYON_SOURCE_DIR="$PWD" &
subdir=$!
wait "$installed"
wait "$subdir"
refused() {  # <component> <expected message>: the components consumer asking for it must fail so
  local log="$BUILD/downstream-refused-$1.log"
  if cmake -S tests/downstream/components -B "$BUILD/downstream-refused-$1" -DCMAKE_PREFIX_PATH="$PREFIX" \
           -DCANYON_BAD_COMPONENT="$1" > "$log" 2>&1; then
    echo "downstream: find_package(canyon COMPONENTS gnss io $1) succeeded" >&2
    return 1
  fi
  grep -q "$2" "$log" || { echo "downstream: asking for $1 failed without '$2':" >&2; cat "$log" >&2; return 1; }
}
refused no_such_component "unknown component 'no_such_component'"  # refused by name
refused engine "CMAKE_DISABLE_FIND_PACKAGE_CHOLMOD"  # the consumer would catch a component needing CHOLMOD
site=$(sed -n 's/^CANYON_PYTHON_INSTALL_DIR:STRING=//p' "$BUILD/CMakeCache.txt")
(cd / && PYTHONPATH="$PREFIX/$site" "${PYTHON:-/usr/bin/python3}" -c \
  "import canyon, sys; assert canyon.__file__.startswith(sys.argv[1]), canyon.__file__; canyon.RobustKernel.huber(1.0)" \
  "$PREFIX") || { echo "downstream: the installed Python package canyon does not import" >&2; exit 1; }
rm -rf "$PREFIX"
echo "downstream: find_package, components, add_subdirectory builds and the Python package passed ($((SECONDS - start)) s)"
