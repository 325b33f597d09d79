#!/usr/bin/env python3
"""Replays a drl dataset (tools/rosbag_to_dataset, drl_simulate) through drl's 3 DoF
localizer from Python, the same pipeline as drl_localize, and writes the accepted poses as a
TUM trajectory.

    examples/python/replay_dataset.py DATASET MAP.yaml [--scan-topic T] [--initial-pose X Y YAW]
                                      [--config FILE.yaml] [--trajectory OUT.tum]

Without --initial-pose the global stage finds the robot (global.method in the parameters).
The module: `cmake --build build/release --target drl_python` builds it into
build/release/tools/python (PYTHONPATH), `cmake --install` into the prefix's Python path.
"""
import argparse
import math
import sys

import numpy as np

import drl


def quaternion(rotation):
    """(qx, qy, qz, qw) of a 3 x 3 rotation matrix (Shepperd's method)."""
    m = rotation
    trace = m[0, 0] + m[1, 1] + m[2, 2]
    if trace > 0.0:
        s = math.sqrt(trace + 1.0) * 2.0
        return ((m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s, 0.25 * s)
    i = int(np.argmax([m[0, 0], m[1, 1], m[2, 2]]))
    j, k = (i + 1) % 3, (i + 2) % 3
    s = math.sqrt(1.0 + m[i, i] - m[j, j] - m[k, k]) * 2.0
    q = [0.0, 0.0, 0.0]
    q[i] = 0.25 * s
    q[j] = (m[j, i] + m[i, j]) / s
    q[k] = (m[k, i] + m[i, k]) / s
    return (q[0], q[1], q[2], (m[k, j] - m[j, k]) / s)


def replay(dataset_dir, map_file, scan_topics=None, initial_pose=None, config=None,
           base_frame="base_footprint", odom_frame="odom"):
    """Yields (stamp, report) for every scan the odometry covers."""
    dataset = drl.Dataset(dataset_dir)
    scans = drl.ScanReplay(dataset, scan_topics, base_frame=base_frame, odom_frame=odom_frame,
                           config=config)
    localizer = drl.PlanarLocalizer(map_file, config)
    if initial_pose is not None:
        # drl_localize sets it at the first scan's stamp.
        localizer.set_pose(initial_pose, scans.scan_stamp(0))
    for k in range(len(scans)):
        try:
            scan = scans.input(k)
        except drl.TransformError:
            continue  # the first or last scans of a recording may lie outside the odometry
        yield scan["stamp"], localizer.update(scan["points"], scan["odometry"], scan["stamp"],
                                              no_return_ends=scan["no_return_ends"])


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("dataset")
    parser.add_argument("map")
    parser.add_argument("--scan-topic", action="append", dest="scan_topics")
    parser.add_argument("--initial-pose", nargs=3, type=float, metavar=("X", "Y", "YAW"))
    parser.add_argument("--config")
    parser.add_argument("--trajectory")
    args = parser.parse_args(argv)
    out = open(args.trajectory, "w") if args.trajectory else None
    accepted = total = 0
    for stamp, report in replay(args.dataset, args.map, args.scan_topics, args.initial_pose,
                                args.config):
        total += 1
        if not report.accepted:
            continue
        accepted += 1
        if out:
            t = report.pose[:3, 3]
            q = quaternion(report.pose[:3, :3])
            out.write("%.9f %.9f %.9f %.9f %.9f %.9f %.9f %.9f\n" % (stamp, *t, *q))
    if out:
        out.close()
    print("%d of %d scans accepted" % (accepted, total))
    return 0


if __name__ == "__main__":
    sys.exit(main())
