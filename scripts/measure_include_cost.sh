#!/usr/bin/env bash
# How much a user pays to include drl: compiles (-O2, one job at a time, N runs each)
# examples/replay_ready_made.cpp, a program that replays a dataset through the
# ready-made 3 DoF localizer with branch and bound, and eigen_only.cpp, which includes only
# <Eigen/Dense>, and prints the compiler's CPU time (user + sys) for each and their ratio.
# CPU time rather than wall time, so that another load on the machine changes it less.
#
# Usage: scripts/measure_include_cost.sh [RUNS]   (default 3; median reported)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
runs="${1:-3}"
cxx="${CXX:-c++}"
flags=(-std=c++20 -O2 -DNDEBUG -I"$root/include" -I"$root/tools/include" -isystem /usr/include/eigen3
       -c -o /dev/null)
median() { sort -n | awk '{a[NR]=$1} END {print (NR % 2) ? a[(NR+1)/2] : (a[NR/2] + a[NR/2+1]) / 2}'; }
measure() {
  for _ in $(seq "$runs"); do
    /usr/bin/time -f "%U %S" "$cxx" "${flags[@]}" "$1" 2>&1 >/dev/null | tail -1 | awk '{print $1 + $2}'
  done | median
}
eigen=$(measure "$root/benchmarks/compile_time/eigen_only.cpp")
replay=$(measure "$root/examples/replay_ready_made.cpp")
instantiation=$(measure "$root/examples/shared/ready_made_localizers.cpp")
awk -v e="$eigen" -v r="$replay" -v i="$instantiation" 'BEGIN {
  printf "eigen_only.cpp     %6.2f s CPU\nreplay_ready_made.cpp  %6.2f s CPU\nratio              %6.2f x\n", e, r, r / e
  printf "(compiled once per program: ready_made_localizers.cpp %6.2f s CPU)\n", i }'
