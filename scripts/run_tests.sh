#!/usr/bin/env bash
# The test command: installs what is missing, builds every target (Release: library checks,
# programs, tests, benchmarks) and runs every test, then builds the tests and the programs
# they run again under AddressSanitizer + UndefinedBehaviorSanitizer and runs every test again.
# Benchmarks are built (not run): benchmarks measure speed, tests check correctness.
#
# Usage: scripts/run_tests.sh [--no-sanitizers]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
bash scripts/install_deps.sh

jobs="${DRL_JOBS:-$(nproc)}"
sanitizers=1
case "${1:-}" in
  --no-sanitizers) sanitizers=0 ;;
  "") ;;
  *) echo "usage: $0 [--no-sanitizers]" >&2; exit 2 ;;
esac
# Ninja schedules every target of a build across the cores (make's top level runs several
# named targets one after another).
generator=(-G Ninja)
if [ -f build/release/CMakeCache.txt ] && ! grep -q '^CMAKE_GENERATOR:INTERNAL=Ninja' build/release/CMakeCache.txt; then
  echo "drl: build/release was configured with another generator; remove it first" >&2
  exit 2
fi

stamp() { date +%s; }
t0=$(stamp)
echo "== Release build =="
cmake -S . -B build/release "${generator[@]}" -DCMAKE_BUILD_TYPE=Release
cmake --build build/release -j "$jobs"
t1=$(stamp)
(cd build/release && ctest --output-on-failure -j "$jobs")
t2=$(stamp)
echo "drl: Release build $((t1 - t0)) s, tests $((t2 - t1)) s"

if [ "$sanitizers" = 1 ]; then
  echo "== ASan + UBSan build =="
  # -O1 with line tables only: much faster to compile than -O2 -g on 2 cores, and ASan's
  # reports still name the file and line. Only the tests and the programs they run are built.
  cmake -S . -B build/sanitize "${generator[@]}" -DCMAKE_BUILD_TYPE=Debug \
        -DCMAKE_CXX_FLAGS_DEBUG="-O1 -g1" -DDRL_SANITIZE=ON -DDRL_BUILD_BENCHMARKS=OFF
  cmake --build build/sanitize -j "$jobs" --target drl_tests
  t3=$(stamp)
  # The structure checks (layers, headers, compile-fail, the installed package) are not about
  # memory errors and ran above.
  (cd build/sanitize && ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 \
     UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
     ctest --output-on-failure -j "$jobs" -R '^drl_tests_')
  t4=$(stamp)
  echo "drl: sanitizer build $((t3 - t2)) s, tests $((t4 - t3)) s"
fi
echo "drl: all tests passed in $(( $(stamp) - t0 )) s"
