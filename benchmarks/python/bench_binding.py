#!/usr/bin/env python3
"""The Python binding's cost per update: the wall time of PlanarLocalizer.update() seen from
Python minus the time the C++ update measured itself (report.timings["total"]), i.e. argument
checks, the GIL release, and building the report object. Per input layout: C-contiguous
float32 / float64 (N, 3), read in place, and float64 (N, 2), copied.

    benchmarks/python/bench_binding.py                       # synthetic room (tests/python)
    benchmarks/python/bench_binding.py --dataset out/jarvis --map MAP.yaml \\
        --scan-topic /driver_laser_navigation/laser_scan --initial-pose 14.937 6.079 3.110

PYTHONPATH must hold the built module (build/release/tools/python). Speed, not correctness:
a benchmark, not a test (scripts/run_benchmarks.sh does not run it; run it on the robot's CPU).
"""
import argparse
import os
import sys
import time

import numpy as np

import drl

HERE = os.path.dirname(os.path.abspath(__file__))


def synthetic_inputs():
    sys.path.insert(0, os.path.join(HERE, "..", "..", "tests", "python"))
    from scenes import pose2, room_grid, scan  # noqa: E402
    grid, shape = room_grid(boxes=((2.0, 1.0, 0.6, 0.4), (5.5, 3.2, 0.5, 0.9), (0.8, 3.6, 1.4, 0.6)))
    path = [(2.0 + 0.02 * k, 2.5 + 0.01 * k, 0.3 + 0.005 * k) for k in range(100)]
    inputs = []
    for k, (x, y, yaw) in enumerate(path):
        pts = scan(shape, x, y, yaw, beams=720, noise=0.003, seed=k)
        inputs.append(dict(points=np.c_[pts, np.zeros(len(pts))].astype(np.float32),
                           odometry=pose2(x, y, yaw), stamp=0.05 * k))
    return grid, inputs, path[0]


def dataset_inputs(args):
    dataset = drl.Dataset(args.dataset)
    scans = drl.ScanReplay(dataset, args.scan_topic)
    inputs = []
    for k in range(len(scans)):
        try:
            inputs.append(scans.input(k))
        except drl.TransformError:
            pass
    return args.map, inputs, tuple(args.initial_pose)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--dataset")
    parser.add_argument("--map")
    parser.add_argument("--scan-topic")
    parser.add_argument("--initial-pose", nargs=3, type=float)
    parser.add_argument("--repeat", type=int, default=10, help="passes over the scans")
    args = parser.parse_args()
    grid, inputs, start = dataset_inputs(args) if args.dataset else synthetic_inputs()
    layouts = {
        "float32 (N, 3), in place": lambda p: np.ascontiguousarray(p, dtype=np.float32),
        "float64 (N, 3), in place": lambda p: np.ascontiguousarray(p, dtype=np.float64),
        "float64 (N, 2), copied": lambda p: np.ascontiguousarray(p[:, :2], dtype=np.float64),
    }
    print("drl Python binding, %d scans x %d passes, load average %s" %
          (len(inputs), args.repeat, " ".join(open("/proc/loadavg").read().split()[:3])))
    print("%-26s %12s %12s %14s %14s" % ("input", "C++ median", "C++ p95", "binding median",
                                         "binding p95"))
    for name, layout in layouts.items():
        localizer = drl.PlanarLocalizer(grid)
        prepared = [(layout(i["points"]), i["odometry"], i["stamp"]) for i in inputs]
        cpp, overhead = [], []
        for rep in range(args.repeat):
            shift = rep * (prepared[-1][2] - prepared[0][2] + 1.0)  # stamps keep increasing
            localizer.set_pose(start, prepared[0][2] + shift - 1e-3)
            for points, odometry, stamp in prepared:
                t0 = time.perf_counter_ns()
                r = localizer.update(points, odometry, stamp + shift)
                wall = (time.perf_counter_ns() - t0) * 1e-9
                cpp.append(r.timings["total"])
                overhead.append(wall - r.timings["total"])
        cpp_us, over_us = np.array(cpp) * 1e6, np.array(overhead) * 1e6
        print("%-26s %9.1f us %9.1f us %11.2f us %11.2f us" %
              (name, np.median(cpp_us), np.percentile(cpp_us, 95), np.median(over_us),
               np.percentile(over_us, 95)))


if __name__ == "__main__":
    main()
