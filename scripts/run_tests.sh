#!/usr/bin/env bash
# The test command: installs what is missing, builds everything (Release), runs every test,
# then builds and runs the tests again under AddressSanitizer + UndefinedBehaviorSanitizer.
# Benchmarks are built (not run) in the Release build. Usage: scripts/run_tests.sh [--no-sanitizers]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
bash scripts/install_deps.sh

jobs="${DRL_JOBS:-$(nproc)}"
sanitizers=1
[ "${1:-}" = "--no-sanitizers" ] && sanitizers=0

echo "== Release build =="
cmake -S . -B build/release -DCMAKE_BUILD_TYPE=Release
cmake --build build/release -j "$jobs"
(cd build/release && ctest --output-on-failure -j "$jobs")

if [ "$sanitizers" = 1 ]; then
  echo "== ASan + UBSan build =="
  # -O1 with line tables only: much faster to compile than -O2 -g on 2 cores, and ASan's
  # reports still name the file and line.
  cmake -S . -B build/sanitize -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG="-O1 -g1" \
        -DDRL_SANITIZE=ON -DDRL_BUILD_BENCHMARKS=OFF
  cmake --build build/sanitize -j "$jobs"
  # The consumer test builds an ordinary (non-sanitized) project; it already ran above.
  (cd build/sanitize && ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 \
     UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
     ctest --output-on-failure -j "$jobs" -E "drl_consumer_project|drl_install_for_consumer")
fi
echo "drl: all tests passed"
