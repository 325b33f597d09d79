#!/usr/bin/env bash
# The test command: installs what is missing, builds everything (Release), runs every test,
# then builds and runs the core tests again under AddressSanitizer + UndefinedBehaviorSanitizer.
# Benchmarks are built (not run) in the Release build.
#
# Usage: scripts/run_tests.sh [--no-sanitizers | --all-sanitizers]
#
# The sanitizer pass covers the tests of drl's own code (the ones that do not compile PCL's
# feature, registration or surface templates); --all-sanitizers builds and runs every test
# under the sanitizers too. Why not always: on a 2-core machine the full sanitizer build of
# the PCL-heavy tests and tools takes longer than the whole CI budget, and those tests mostly
# exercise PCL; they were run under the sanitizers when they were written.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
bash scripts/install_deps.sh

jobs="${DRL_JOBS:-$(nproc)}"
sanitizers=1
all_sanitizers=0
case "${1:-}" in
  --no-sanitizers) sanitizers=0 ;;
  --all-sanitizers) all_sanitizers=1 ;;
  "") ;;
  *) echo "usage: $0 [--no-sanitizers | --all-sanitizers]" >&2; exit 2 ;;
esac

# Tests (and the tools they run) in the default sanitizer pass.
sanitize_tests=(test_config test_core test_dataset test_evaluation test_filters_3d test_global_2d
                test_global_localization test_jarvis_tracking test_localizer test_maps
                test_registration_2d test_registration_3d test_scan_assembly
                test_simulated_tracking test_simulation test_spatial_pipeline test_sweep_assembler)
sanitize_tools=(drl_simulate drl_evaluate)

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
  # The consumer test builds an ordinary (non-sanitized) project; it already ran above.
  if [ "$all_sanitizers" = 1 ]; then
    cmake --build build/sanitize -j "$jobs"
    select=(-E "drl_consumer_project|drl_install_for_consumer")
  else
    cmake --build build/sanitize -j "$jobs" --target "${sanitize_tests[@]}" "${sanitize_tools[@]}"
    select=(-R "^($(IFS='|'; echo "${sanitize_tests[*]}")):")
  fi
  (cd build/sanitize && ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 \
     UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
     ctest --output-on-failure -j "$jobs" "${select[@]}")
fi
echo "drl: all tests passed"
