#!/usr/bin/env bash
# The main example on data the project makes itself: installs what is missing, builds, simulates
# 25 s of a robot with a NAV350-like laser in a synthetic room (2 cm map) (exact ground truth), localizes
# it with drl_localize and scores the result with drl_evaluate (summary + PNG plot).
# The plot is drawn by scripts/plot_evaluation.py (python3 with matplotlib, see install_deps.sh).
# Output in out/example/. Usage: scripts/run_example.sh [extra drl_simulate options]
# Environment: DRL_BUILD_DIR (default build/release; an existing build tree is reused as it is
# configured), DRL_JOBS (parallel compile jobs, default: the number of cores).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
bash scripts/install_deps.sh
bin="${DRL_BUILD_DIR:-build/release}"
if [ -f "$bin/CMakeCache.txt" ]; then
  cmake "$bin" > /dev/null
else
  cmake -S . -B "$bin" -DCMAKE_BUILD_TYPE=Release > /dev/null
fi
cmake --build "$bin" -j "${DRL_JOBS:-$(nproc)}" --target drl_simulate drl_localize drl_evaluate

out=out/example
rm -rf "$out"
mkdir -p "$out"
echo "== simulating (drl_simulate) =="
"$bin/tools/drl_simulate" "$out/sim" --seed 1 --map-resolution 0.02 "$@"
pose=$(awk '$1 == "initial_pose" { print $2, $3, $4 }' "$out/sim/simulation.txt")
scans=$(awk '$1 == "scans" && $2 == "/scan" { print $4 }' "$out/sim/dataset.txt")
echo "== localizing (drl_localize) from the initial pose $pose =="
"$bin/examples/drl_localize" --dataset "$out/sim" --map "$out/sim/map.yaml" --scan-topic /scan \
  --initial-pose "$pose" --trajectory "$out/estimate.tum" --diagnostics "$out/diagnostics.csv"
echo "== odometry alone, for comparison =="
"$bin/examples/drl_localize" --dataset "$out/sim" --map "$out/sim/map.yaml" --scan-topic /scan \
  --initial-pose "$pose" --trajectory "$out/odometry.tum" --odometry-only --quiet > /dev/null
"$bin/tools/drl_evaluate" "$out/odometry.tum" "$out/sim/ground_truth.tum" | grep -E "translation|rotation \("
echo "== evaluating (drl_evaluate) =="
"$bin/tools/drl_evaluate" "$out/estimate.tum" "$out/sim/ground_truth.tum" --sensor-updates "$scans" \
  --plot "$out/evaluation.png" --map "$out/sim/map.yaml"
echo "plot: $out/evaluation.png   diagnostics: $out/diagnostics.csv"
