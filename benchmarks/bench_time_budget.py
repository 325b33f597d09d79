#!/usr/bin/env python3
"""The update time budget on the Jarvis bag (preprocessing.max_update_time; issue 12): for each
budget, drl_localize replays the bag with the README's initial pose, and this prints the
update time's median / p95 / max (the diagnostics' total_ms: preprocessing, registration,
validation), the sample sizes the budget chose, and the accuracy against the ground truth
(drl_evaluate, the dataset's protocol). With --load, a busy loop runs on the other core for
the whole measurement, as another process on a 2-core robot computer would.

    benchmarks/bench_time_budget.py [--build build/release] [--dataset DIR] [--load]
        [--budgets 0 0.05 0.1 0.5] [--repeats 3]

Budgets are in ms; 0 is the fixed sample of preprocessing.max_points (500). The dataset is
tools/rosbag_to_dataset's conversion of jarvis_circular_path_fast.bag (made in
<build>/bench_cache/jarvis when absent). A benchmark, not a test: it asserts nothing.
"""
import argparse
import csv
import multiprocessing
import os
import re
import statistics
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SHARED = os.path.join(os.path.dirname(ROOT), "shared", "datasets", "jarvis")
SCAN_TOPIC = "/driver_laser_navigation/laser_scan"
GT_CORRECTION = "-14.51151285146342 -3.732753388857713 0.02680906954013"


def busy():
    while True:
        pass


def percentile(values, q):
    s = sorted(values)
    return s[min(len(s) - 1, int(q * len(s)))]


def run(build, dataset, budget_ms, scratch, k):
    config = os.path.join(scratch, "budget.yaml")
    with open(config, "w") as f:
        f.write("preprocessing:\n  max_update_time: %.9g\n" % (budget_ms * 1e-3))
    tum = os.path.join(scratch, "est_%g_%d.tum" % (budget_ms, k))
    csv_path = os.path.join(scratch, "diag_%g_%d.csv" % (budget_ms, k))
    subprocess.run([os.path.join(build, "examples/drl_localize"), "--dataset", dataset, "--map",
                    os.path.join(SHARED, "i-108_10mm.yaml"), "--scan-topic", SCAN_TOPIC,
                    "--initial-pose", "14.937 6.079 3.110", "--config", config, "--trajectory",
                    tum, "--diagnostics", csv_path, "--quiet", "--map-cache", "none"], check=True,
                   capture_output=True)
    rows = list(csv.DictReader(open(csv_path)))
    times = [float(r["total_ms"]) for r in rows]
    points = [int(r["points_filtered"]) for r in rows]
    accepted = sum(r["status"] in ("tracking", "recovered", "relocalized") for r in rows)
    ev = subprocess.run([os.path.join(build, "tools/drl_evaluate"), tum,
                         os.path.join(dataset, "ground_truth.tum"), "--gt-correction",
                         GT_CORRECTION, "--gt-time-offset", "-0.135", "--sensor-updates", "204"],
                        check=True, capture_output=True, text=True).stdout
    t = re.search(r"translation \(mm\)\s+([\d.]+)\s+([\d.]+)", ev)
    r = re.search(r"rotation \(deg\)\s+([\d.]+)\s+([\d.]+)", ev)
    return times, points, accepted, len(rows), (float(t.group(1)), float(t.group(2)),
                                                 float(r.group(1)), float(r.group(2)))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--build", default=os.path.join(ROOT, "build/release"))
    ap.add_argument("--dataset")
    ap.add_argument("--load", action="store_true", help="a busy loop on the other core")
    ap.add_argument("--budgets", type=float, nargs="+", default=[0, 0.05, 0.1, 0.5])
    ap.add_argument("--repeats", type=int, default=3)
    a = ap.parse_args()
    dataset = a.dataset or os.path.join(a.build, "bench_cache/jarvis")
    if not os.path.exists(os.path.join(dataset, "dataset.txt")):
        subprocess.run([sys.executable, os.path.join(ROOT, "tools/rosbag_to_dataset"),
                        os.path.join(SHARED, "jarvis_circular_path_fast.bag"), dataset,
                        "--ground-truth-topic", "/pose_ground_truth"], check=True)
    load = None
    if a.load:
        load = multiprocessing.Process(target=busy, daemon=True)
        load.start()
    try:
        print("budget_ms  updates  accepted  median_ms  p95_ms  max_ms  within  points(min/median/max)"
              "  translation_mm  rotation_deg%s" % ("  (other core busy)" if a.load else ""))
        with tempfile.TemporaryDirectory() as scratch:
            for budget in a.budgets:
                for k in range(a.repeats):
                    times, points, accepted, n, acc = run(a.build, dataset, budget, scratch, k)
                    within = (sum(t <= budget for t in times) / len(times)) if budget else float("nan")
                    print("%9s  %7d  %8d  %9.4f  %6.4f  %6.4f  %6.1f%%  %4d/%4d/%4d  %6.2f +- %5.2f"
                          "  %6.3f +- %5.3f" %
                          (budget or "none", n, accepted, statistics.median(times),
                           percentile(times, 0.95), max(times), 100 * within, min(points),
                           int(statistics.median(points)), max(points), *acc))
    finally:
        if load:
            load.terminate()


if __name__ == "__main__":
    main()
