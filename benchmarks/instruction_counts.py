#!/usr/bin/env python3
"""Machine-independent cost figures (issue 12): instructions executed per update and per stage,
counted by Valgrind's callgrind (this VM exposes no hardware counters to `perf stat`), for
drl_localize on the Jarvis bag (3 DoF) and drl_localize_3d on a simulated Kinect flight over the
ASL arena (6 DoF). An instruction count does not depend on the machine's load or clock, so a
user can estimate the time on a target CPU as instructions / (IPC x clock) (docs/benchmarks.md).

    benchmarks/instruction_counts.py [--build build/release] [--frames 30] [--keep DIR]

Needs valgrind (Debian package `valgrind`). Each run takes about a minute under callgrind.
Counted: the inclusive instructions of drl's functions that are not inlined in the Release
build, matched by name in callgrind_annotate's inclusive listing; a stage whose function the
compiler inlined into its caller shows as "inlined" (its instructions are in the caller's).
A benchmark, not a test: it asserts nothing.
"""
import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SHARED = os.path.join(os.path.dirname(ROOT), "shared", "datasets")

# (label, regular expression on the demangled name, "update" or "once"), the update first.
# The largest inclusive count among a label's matches is taken (the outermost call).
def update_stages(preprocessor, registration, preprocessing_parts=(), validation_parts=()):
    """The rows of Localizer::update, the same in both pipelines but for the preprocessor and
    the registration (and what is counted inside them)."""
    return [
        ("update (Localizer::update)", r"drl::Localizer<.*>::update<", "update"),
        ("  preprocessing", preprocessor, "update"),
        *preprocessing_parts,
        ("  tracking stage (ICP + validation)", r"drl::Localizer<.*>::runStage<", "update"),
        ("    registration (ICP)", registration, "update"),
        ("    validation", r"drl::EuclideanValidator::validate<", "update"),
        *validation_parts,
    ]


PLANAR_STAGES = update_stages(
    r"drl::PlanarPreprocessor<.*>::apply<", r"drl::Icp2<.*>::align<",
    preprocessing_parts=[("    of it the voxel grid", r"drl::VoxelGrid<2>::filter", "update")],
    validation_parts=[("      of it the free-space check", r"drl::countBeamsThroughMap<",
                       "update")]) + [
    ("scan assembly (de-skew, before the update)", r"drl::ScanReplay::input\(", "update"),
    ("map preparation (whole run, once)", r"drl::makePlanarLocalizer<", "once"),
    ("  of it the nearest-neighbour grid", r"drl::LookupGrid2::build\(", "once"),
    ("dataset reading (whole run, once)", r"drl::readDataset\(", "once"),
]
SPATIAL_STAGES = update_stages(r"drl::SpatialPreprocessor::apply<", r"drl::Icp3<.*>::align<") + [
    ("cloud file read (before the update)", r"drl::Dataset::loadCloud\(", "update"),
    ("map preparation (whole run, once)", r"drl::makeSpatialLocalizer<", "once"),
    ("  of it the nearest-point voxel hash", r"drl::VoxelHash3::build\(", "once"),
    ("map file reading (whole run, once)", r"drl::loadPointCloudFile\(", "once"),
]


def callgrind(cmd, out):
    subprocess.run(["valgrind", "--tool=callgrind", "--callgrind-out-file=" + out] + cmd,
                   check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    text = subprocess.run(["callgrind_annotate", "--inclusive=yes", "--threshold=100", out],
                          check=True, capture_output=True, text=True).stdout
    rows = []
    for line in text.splitlines():
        m = re.match(r"\s*([\d,]+) \([\s\d.]+%\)\s+(.*?):(.*) \[", line)
        if m:
            rows.append((int(m.group(1).replace(",", "")), m.group(3)))
    total = re.search(r"([\d,]+) \([\s\d.]+%\)\s+PROGRAM TOTALS", text)
    return rows, int(total.group(1).replace(",", "")) if total else 0


def report(title, rows, total, stages, updates):
    print("\n%s: %d updates, %.1f M instructions in the whole run" % (title, updates, total / 1e6))
    print("  %-44s %20s %9s" % ("", "instructions", "of update"))
    update = None
    for label, pattern, kind in stages:
        hits = [ir for ir, fn in rows if re.search(pattern, fn)]
        if not hits:
            print("  %-44s %20s" % (label, "inlined"))
            continue
        count = max(hits) / (updates if kind == "update" else 1)
        if update is None:
            update = count
        share = "%8.1f%%" % (100 * count / update) if kind == "update" and label.startswith("  ") else ""
        unit = "per update" if kind == "update" else "once"
        print("  %-44s %9.3f M %-10s %s" % (label, count / 1e6, unit, share))


def lines(path):
    return sum(1 for _ in open(path)) - 1  # minus the header


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--build", default=os.path.join(ROOT, "build/release"))
    ap.add_argument("--frames", type=int, default=30, help="6 DoF: simulated 640 x 480 frames")
    ap.add_argument("--keep", help="keep the callgrind files in this directory")
    a = ap.parse_args()
    if not shutil.which("valgrind"):
        sys.exit("instruction_counts: valgrind is not installed (apt-get install valgrind)")
    scratch = a.keep or tempfile.mkdtemp(prefix="drl_icount_")
    os.makedirs(scratch, exist_ok=True)
    b = a.build

    # 3 DoF: the Jarvis bag as the README replays it.
    jarvis = os.path.join(b, "bench_cache/jarvis")
    if not os.path.exists(os.path.join(jarvis, "dataset.txt")):
        subprocess.run([sys.executable, os.path.join(ROOT, "tools/rosbag_to_dataset"),
                        os.path.join(SHARED, "jarvis/jarvis_circular_path_fast.bag"), jarvis,
                        "--ground-truth-topic", "/pose_ground_truth"], check=True)
    diag = os.path.join(scratch, "jarvis.csv")
    rows, total = callgrind([os.path.join(b, "examples/drl_localize"), "--dataset", jarvis,
                             "--map", os.path.join(SHARED, "jarvis/i-108_10mm.yaml"),
                             "--scan-topic", "/driver_laser_navigation/laser_scan",
                             "--initial-pose", "14.937 6.079 3.110", "--diagnostics", diag,
                             "--quiet", "--map-cache", "none"],  # the map's preparation counted
                            os.path.join(scratch, "callgrind.jarvis"))
    report("3 DoF, Jarvis bag, drl_localize (500 points)", rows, total, PLANAR_STAGES, lines(diag))

    # 6 DoF: full Kinect frames over the ASL arena map.
    arena = os.path.join(SHARED, "asl_arena/flying_arena_map.ply")
    data = os.path.join(scratch, "arena")
    if not os.path.exists(os.path.join(data, "dataset.txt")):
        subprocess.run([os.path.join(b, "tools/drl_simulate_depth"), data, "--map", arena,
                        "--frames", str(a.frames)], check=True, stdout=subprocess.DEVNULL)
    initial = next(l.split()[1:7] for l in open(os.path.join(data, "simulation.txt"))
                   if l.startswith("initial_pose "))
    diag3 = os.path.join(scratch, "arena.csv")
    rows, total = callgrind([os.path.join(b, "examples/drl_localize_3d"), "--dataset", data,
                             "--map", arena, "--initial-pose", " ".join(initial),
                             "--diagnostics", diag3, "--quiet", "--map-cache", "none"],
                            os.path.join(scratch, "callgrind.arena"))
    report("6 DoF, simulated Kinect 640 x 480 over the ASL arena, drl_localize_3d", rows, total,
           SPATIAL_STAGES, lines(diag3))
    if not a.keep:
        shutil.rmtree(scratch)


if __name__ == "__main__":
    main()
