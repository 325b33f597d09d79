#!/usr/bin/env bash
# The test command: installs what is missing, builds every target once under AddressSanitizer +
# UndefinedBehaviorSanitizer (library checks, programs, tests, benchmarks) and runs every test
# there. One build instead of a Release build plus a sanitizer build of the same tests: every
# test runs under the sanitizers, and the machine compiles the code once.
# Benchmarks are built (not run): benchmarks measure speed, tests check correctness.
#
# Usage: scripts/run_tests.sh [--release]
#   --release  build in Release without sanitizers instead (build/release) and run every test
#              there: the configuration the README's speed and accuracy figures come from.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
bash scripts/install_deps.sh

jobs="${DRL_JOBS:-$(nproc)}"
mode=sanitize
case "${1:-}" in
  --release) mode=release ;;
  "") ;;
  *) echo "usage: $0 [--release]" >&2; exit 2 ;;
esac
build="build/$mode"
# Ninja schedules every target of a build across the cores (make's top level runs several
# named targets one after another).
if [ -f "$build/CMakeCache.txt" ] && ! grep -q '^CMAKE_GENERATOR:INTERNAL=Ninja' "$build/CMakeCache.txt"; then
  echo "drl: $build was configured with another generator; remove it first" >&2
  exit 2
fi

if [ "$mode" = sanitize ] && [ -f "$build/CMakeCache.txt" ] &&
   ! grep -q '^CMAKE_CXX_COMPILER:.*clang++' "$build/CMakeCache.txt"; then
  echo "drl: $build was configured with another compiler; remove it first" >&2
  exit 2
fi

stamp() { date +%s; }
t0=$(stamp)
if [ "$mode" = sanitize ]; then
  echo "== ASan + UBSan build =="
  # -O2 with line tables only: the reports still name the file and line (inlined frames
  # included). Under ASan + UBSan, -O2 compiles as fast as -O1 and runs faster, since -O1
  # leaves Eigen's small expression functions out of line. Measured on the 2-core VM: the
  # 6 DoF test unit 133 s to compile against 136 s, and the arena tracking update 12.8 ms
  # median against 19.2 ms with that unit at -O2; two fresh-clone runs of this script, -O2
  # then -O1: build 885 s and 882 s, tests 326 s and 350 s.
  # Clang: under ASan + UBSan it compiles drl's template-heavy translation units 1.6-1.8 times
  # faster than GCC 12 (measured per unit on the 2-core VM); the Release build, where the
  # speed figures come from, stays on the system compiler.
  cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG="-O2 -g1" \
        -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DDRL_SANITIZE=ON
  export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
  export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
else
  echo "== Release build =="
  cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release
fi
cmake --build "$build" -j "$jobs"
t1=$(stamp)
# One test more than cores: the ROS graph tests spend most of their time waiting on real-time
# bag playback (tests/CMakeLists.txt starts the longest of them first).
(cd "$build" && ctest --output-on-failure -j "$((jobs + 1))")
t2=$(stamp)
echo "drl: $mode build $((t1 - t0)) s, tests $((t2 - t1)) s; all tests passed in $((t2 - t0)) s"
