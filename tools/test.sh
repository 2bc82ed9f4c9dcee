#!/usr/bin/env bash
# The test command: sets up, then builds and runs the whole suite twice -
#   1. g++, C++17, ASan + UBSan
#   2. clang++, C++20, against the single header, with the fuzzers (run briefly)
#      and the benchmarks built
#   3. g++ -O3 build of the examples, as tools/run.sh builds them
# - both with -Wall -Wextra -Wpedantic -Werror -fno-exceptions -fno-rtti, and line tables
#   only for debug info (-g1 / -gline-tables-only): enough for symbolized sanitizer
#   reports, and it halves the compile time of the large creature translation units.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh

build=${PELT_BUILD_DIR:-build}
jobs=${PELT_JOBS:-$(nproc)}
total_passed=0
total_failed=0

run_config() {
  local name=$1; shift
  echo "== pelt tests: $name" >&2
  cmake -S . -B "$build/$name" -G Ninja -DPELT_BUILD_TESTS=ON -DPELT_BUILD_EXAMPLES=ON "$@" >"$build/$name.configure.log" \
    || { cat "$build/$name.configure.log"; exit 1; }
  cmake --build "$build/$name" -j "$jobs" || { echo "pelt tests: $name failed to build" >&2; total_failed=$((total_failed + 1)); return 1; }
  local log="$build/$name.ctest.log" rc=0
  (cd "$build/$name" && ctest --output-on-failure -j "$jobs" --timeout 1200) 2>&1 | tee "$log" || rc=1
  local line
  line=$(grep -E "tests passed, [0-9]+ tests failed out of [0-9]+" "$log" | tail -n 1 || true)
  if [[ -z "$line" ]]; then echo "pelt tests: $name ran no test summary" >&2; exit 1; fi
  local failed total
  failed=$(sed -E 's/.*tests passed, ([0-9]+) tests failed out of ([0-9]+).*/\1/' <<<"$line")
  total=$(sed -E 's/.*tests passed, ([0-9]+) tests failed out of ([0-9]+).*/\2/' <<<"$line")
  total_passed=$((total_passed + total - failed))
  total_failed=$((total_failed + failed))
  return $rc
}

mkdir -p "$build"
status=0
run_config gcc-cxx17-asan -DCMAKE_CXX_COMPILER=g++ -DCMAKE_CXX_STANDARD=17 -DCMAKE_BUILD_TYPE=Debug \
  "-DCMAKE_CXX_FLAGS_DEBUG=-g1 -O1" -DPELT_SANITIZE=ON || status=1
run_config clang-cxx20-single -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_CXX_STANDARD=20 -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O2 -gline-tables-only -DNDEBUG" \
  -DPELT_USE_SINGLE_INCLUDE=ON -DPELT_BUILD_FUZZERS=ON -DPELT_BUILD_BENCHMARKS=ON || status=1
# 3. what tools/run.sh builds: g++ -O3 examples (catches optimizer-only warnings)
echo "== pelt tests: gcc-release examples" >&2
if cmake -S . -B "$build/gcc-release" -G Ninja -DCMAKE_BUILD_TYPE=Release -DPELT_BUILD_TESTS=OFF -DPELT_BUILD_EXAMPLES=ON \
     >"$build/gcc-release.configure.log" && cmake --build "$build/gcc-release" -j "$jobs"; then
  total_passed=$((total_passed + 1))
else
  echo "pelt tests: the Release examples failed to build" >&2
  total_failed=$((total_failed + 1)); status=1
fi
echo "pelt: $total_passed passed, $total_failed failed"
exit $status
