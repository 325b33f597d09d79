#!/usr/bin/env bash
# The soak runs of docs/reliability.md: the 3 DoF and the 6 DoF Localizer on simulated data,
# 2 hours of it at 10 Hz each (72 000 updates), checking that every pose is accepted and right,
# that no update allocates after the warm-up, and that the resident memory at the end is within
# 1 MiB of the memory after the first minute (tests/test_steady_state.cpp, hidden from ctest).
# Usage: scripts/soak.sh [BUILD_DIR] [SECONDS]   (defaults build/release, 7200)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bin="$(realpath "${1:-$root/build/release}")/tests/drl_tests_core"
[ -x "$bin" ] || { echo "soak.sh: $bin not found (build the tests first)" >&2; exit 2; }
DRL_SOAK_SECONDS="${2:-7200}" "$bin" "[soak]" --durations yes
