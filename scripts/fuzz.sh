#!/usr/bin/env bash
# Longer fuzzing than the test command's fixed-budget runs: every libFuzzer target of
# tests/fuzz for SECONDS each (default 300), under ASan + UBSan, in the sanitized build of
# scripts/run_tests.sh (configured and built here when missing). Each target keeps its corpus
# in build/sanitize/fuzz_long/<target>/corpus across runs, so repeated runs go deeper; the
# committed seeds (tests/fuzz/corpus/<target>) are read only. A crash, leak, hang or
# oversized allocation stops that target with its input saved in build/sanitize/fuzz_long/
# <target>/ and makes the script exit 1 after the others have run; turn each one into a
# regression seed (tests/fuzz/corpus/<target>/) once it is fixed.
#
# Usage: scripts/fuzz.sh [SECONDS] [TARGET...]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
seconds="${1:-300}"
shift || true
build=build/sanitize
if [ ! -f "$build/build.ninja" ]; then
  cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG="-O1 -g1" \
        -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DDRL_SANITIZE=ON
fi
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  mapfile -t targets < <(cd tests/fuzz && ls fuzz_*.cpp | sed 's/\.cpp$//')
fi
cmake --build "$build" --target "${targets[@]}"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
failed=()
for t in "${targets[@]}"; do
  work="$build/fuzz_long/$t"
  mkdir -p "$work/corpus" "$work/tmp"
  seeds=(tests/fuzz/corpus/"$t")
  [ "$t" = fuzz_parameters ] && seeds+=(examples/config)
  echo "== $t: ${seconds} s =="
  if ! TMPDIR="$work/tmp" "$build/tests/fuzz/$t" -max_total_time="$seconds" -max_len=4096 \
        -timeout=20 -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$work/" \
        "$work/corpus" "${seeds[@]}"; then
    failed+=("$t")
  fi
done
if [ ${#failed[@]} -gt 0 ]; then
  echo "drl: fuzzing found inputs that fail in: ${failed[*]} (saved under $build/fuzz_long/)" >&2
  exit 1
fi
echo "drl: ${#targets[@]} fuzz targets ran ${seconds} s each without a failure"
