#!/usr/bin/env bash
# The Jarvis circular bag localized in setups that must never give a confident wrong pose
# (docs/reliability.md): the right map (the control), the map inverted (negate: 1), a map
# occupied everywhere, the laser mounted upside down in the transforms (a mirrored scan), and
# the map of another building (guardian's lab); and the right map with a global search given
# too few orientations (60 degree steps). Each runs with the README's initial pose and
# without one (the global stage), and reports how many poses were accepted and the largest
# error among them against the ground truth (drl_evaluate, the dataset README's protocol).
# Usage: scripts/hostile_jarvis.sh [BUILD_DIR] [OUT_DIR]   (defaults build/release, out/hostile)
# Needs ../shared/datasets and python3-rosbag (scripts/install_deps.sh).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bin="$(realpath "${1:-$root/build/release}")"
out="$(realpath -m "${2:-$root/out/hostile}")"
data="$root/../shared/datasets"
mkdir -p "$out"

[ -f "$out/jarvis/dataset.txt" ] ||
  "$root/tools/rosbag_to_dataset" "$data/jarvis/jarvis_circular_path_fast.bag" "$out/jarvis" \
    --ground-truth-topic /pose_ground_truth > /dev/null
# Upside down: the laser's transform rolled by 180 degrees mirrors every scan.
rm -rf "$out/jarvis_mirrored"
cp -r "$out/jarvis" "$out/jarvis_mirrored"
awk '$3 == "base_laser_navigation_link" { $7 = 1; $8 = 0; $9 = 0; $10 = 0 } { print }' \
  "$out/jarvis/tf.txt" > "$out/jarvis_mirrored/tf.txt"
sed "s#^image: .*#image: $data/jarvis/i-108_10mm.pgm#; s/^negate: 0/negate: 1/" \
  "$data/jarvis/i-108_10mm.yaml" > "$out/inverted.yaml"
python3 - "$out" << 'EOF'
import sys
out, w, h = sys.argv[1], 411, 153  # the Jarvis map's extent in 5 cm cells, all black
open(f"{out}/all_occupied.pgm", "wb").write(b"P5\n%d %d\n255\n" % (w, h) + bytes(w * h))
open(f"{out}/all_occupied.yaml", "w").write(
    "image: all_occupied.pgm\nresolution: 0.05\norigin: [0.0, 0.0, 0.0]\nnegate: 0\n"
    "occupied_thresh: 0.65\nfree_thresh: 0.196\n")
EOF

printf 'global:\n  branch_and_bound:\n    angular_step_deg: 60\n' > "$out/coarse_orientations.yaml"

run() {  # name dataset map start [extra drl_localize arguments]
  local name=$1 dataset=$2 map=$3 start=$4 args=("${@:5}")
  [ "$start" = given ] && args+=(--initial-pose "14.937 6.079 3.110")
  local status=0
  "$bin/examples/drl_localize" --dataset "$dataset" --map "$map" \
    --scan-topic /driver_laser_navigation/laser_scan --map-cache none "${args[@]}" \
    --trajectory "$out/$name-$start.tum" > "$out/$name-$start.log" 2>&1 || status=$?
  local accepted=0  # a run refused at load (exit 2) writes no trajectory
  [ -f "$out/$name-$start.tum" ] && accepted=$(grep -vc '^#' "$out/$name-$start.tum" || true)
  if [ "$accepted" -gt 0 ]; then
    "$bin/tools/drl_evaluate" "$out/$name-$start.tum" "$out/jarvis/ground_truth.tum" \
      --gt-correction "-14.51151285146342 -3.732753388857713 0.02680906954013" \
      --gt-time-offset -0.135 --sensor-updates 204 --json "$out/$name-$start.json" > /dev/null
    python3 - "$name" "$start" "$accepted" "$out/$name-$start.json" << 'EOF'
import json, sys
name, start, accepted, path = sys.argv[1:]
s = json.load(open(path))
t, r = s["translation_error_mm"], s["rotation_error_deg"]
print(f"{name:18s} {start:6s} accepted {accepted:>3s}/204  mean {t['mean']:9.1f} mm  "
      f"max {t['max']:9.1f} mm  max {r['max']:6.2f} deg")
EOF
  else
    printf '%-18s %-6s accepted   0/204  (exit %d)\n' "$name" "$start" "$status"
  fi
}

for start in given global; do
  run right "$out/jarvis" "$data/jarvis/i-108_10mm.yaml" $start
  run inverted "$out/jarvis" "$out/inverted.yaml" $start
  run all-occupied "$out/jarvis" "$out/all_occupied.yaml" $start
  run mirrored-laser "$out/jarvis_mirrored" "$data/jarvis/i-108_10mm.yaml" $start
  run other-building "$out/jarvis" "$data/guardian/lab_slam.yaml" $start
done
# A global search given too few orientations (60 degree steps, six headings).
run coarse-orientations "$out/jarvis" "$data/jarvis/i-108_10mm.yaml" global \
  --config "$out/coarse_orientations.yaml"
