"""drl.PlanarLocalizer on a synthetic room: tracking, zero-copy input, the same pose whatever
the input layout, global localization, parameters from a dict."""
import math
import threading
import time

import numpy as np
import pytest

import drl
from scenes import pose2, room_grid, scan, yaw_of

TRUE_PATH = [(2.0 + 0.05 * k, 2.5 + 0.02 * k, 0.3 + 0.01 * k) for k in range(20)]


@pytest.fixture(scope="module")
def room():
    return room_grid()


def drive(localizer, room, path=TRUE_PATH, layout=lambda p: p):
    reports = []
    for k, (x, y, yaw) in enumerate(path):
        points = scan(room[1], x, y, yaw, noise=0.003, seed=k)
        reports.append(localizer.update(layout(points), pose2(x, y, yaw), 0.1 * k))
    return reports


def test_tracks_a_synthetic_room_within_millimetres(room):
    grid, shape = room
    localizer = drl.PlanarLocalizer(grid)
    x, y, yaw = TRUE_PATH[0]
    localizer.set_pose((x + 0.08, y - 0.05, yaw + 0.03), 0.0)  # a rough initial pose
    reports = drive(localizer, room)
    assert all(r.accepted for r in reports)
    for r, (x, y, yaw) in list(zip(reports, TRUE_PATH))[3:]:
        assert np.hypot(r.pose[0, 3] - x, r.pose[1, 3] - y) < 0.01
        assert abs(yaw_of(r.pose) - yaw) < math.radians(0.5)
    last = reports[-1]
    assert last.status in ("tracking", "recovered")
    assert last.covariance.shape == (6, 6)
    assert last.covariance[0, 0] > 0.0 and last.covariance[5, 5] > 0.0
    assert 0.9 < last.validation["inlier_ratio"] <= 1.0
    assert last.timings["total"] > 0.0
    assert localizer.pose is not None and np.allclose(localizer.pose, last.pose)


def test_c_contiguous_input_is_read_in_place_and_every_layout_gives_the_same_pose(room):
    grid, _ = room
    layouts = {
        "float32 (N, 3)": (lambda p: np.ascontiguousarray(np.c_[p, np.zeros(len(p))],
                                                          dtype=np.float32), False),
        "float64 (N, 3)": (lambda p: np.ascontiguousarray(np.c_[p, np.zeros(len(p))]), False),
        "float64 (N, 2)": (lambda p: np.ascontiguousarray(p), True),
        "float32 Fortran order": (lambda p: np.asfortranarray(np.c_[p, np.zeros(len(p))],
                                                               dtype=np.float32), True),
        "float32 strided view": (lambda p: np.c_[p, np.zeros(len(p)), np.ones(len(p))]
                                 .astype(np.float32)[:, :3], True),
    }
    poses = {}
    for name, (layout, copied) in layouts.items():
        localizer = drl.PlanarLocalizer(grid)
        localizer.set_pose(TRUE_PATH[0], 0.0)
        reports = drive(localizer, room, TRUE_PATH[:6], layout)
        assert localizer.last_input_copied is copied, name
        poses[name] = np.array([r.pose for r in reports])
    # float32 input: the same floats whether viewed or copied; float64 input is rounded to
    # float by the preprocessing either way.
    reference = poses["float32 (N, 3)"]
    for name, p in poses.items():
        assert np.array_equal(p, reference) or name.startswith("float64"), name
    assert np.array_equal(poses["float64 (N, 3)"], poses["float64 (N, 2)"])


def test_global_stage_finds_the_robot_without_an_initial_pose():
    # A third box: with two small ones the room is nearly symmetric, and the global stage
    # reports the mirrored pose as a close rival (ambiguous) instead of choosing.
    grid, shape = room_grid(boxes=((2.0, 1.0, 0.6, 0.4), (5.5, 3.2, 0.5, 0.9), (0.8, 3.6, 1.4, 0.6)))
    localizer = drl.PlanarLocalizer(grid, {"global": {"method": "branch_and_bound"}})
    x, y, yaw = TRUE_PATH[0]
    r = localizer.update(scan(shape, x, y, yaw), None, 0.0)
    assert r.global_ran
    assert r.accepted and r.status == "relocalized"
    assert np.hypot(r.pose[0, 3] - x, r.pose[1, 3] - y) < 0.05
    assert abs(yaw_of(r.pose) - yaw) < math.radians(2)
    assert len(r.global_hypotheses) >= 1
    best = r.global_hypotheses[0]
    assert best["pose"].shape == (4, 4) and best["validated"]


def test_a_symmetric_room_is_reported_ambiguous_and_no_pose_is_accepted():
    grid, shape = room_grid(boxes=())
    localizer = drl.PlanarLocalizer(grid)
    r = localizer.update(scan(shape, *TRUE_PATH[0]), None, 0.0)
    assert r.global_ran and r.ambiguous
    assert not r.accepted
    assert len(r.global_hypotheses) >= 2


def test_without_a_global_stage_nothing_is_accepted_before_a_pose_is_set(room):
    grid, shape = room
    localizer = drl.PlanarLocalizer(grid, {"global": {"method": "none"}})
    r = localizer.update(scan(shape, *TRUE_PATH[0]), None, 0.0)
    assert not r.accepted and r.status == "not_initialized"
    localizer.set_pose(pose2(*TRUE_PATH[0]))
    assert localizer.update(scan(shape, *TRUE_PATH[0]), None, 0.1).accepted
    localizer.clear_pose()
    assert localizer.pose is None


def test_parameters_from_a_dict_take_effect(room):
    grid, shape = room
    few = drl.PlanarLocalizer(grid, {"preprocessing": {"max_points": 50}})
    few.set_pose(TRUE_PATH[0])
    r = few.update(scan(shape, *TRUE_PATH[0]), None, 0.0)
    assert r.points_filtered <= 50 < r.points_in


def test_non_finite_scan_points_are_dropped_like_no_returns(room):
    grid, shape = room
    localizer = drl.PlanarLocalizer(grid)
    localizer.set_pose(TRUE_PATH[0])
    points = scan(shape, *TRUE_PATH[0])
    points[::10] = np.nan
    points[1::10, 0] = np.inf
    r = localizer.update(points, None, 0.0)
    assert r.accepted
    assert r.points_in == len(points)
    assert np.isfinite(r.pose).all()


def test_map_points_come_back_as_an_array(room):
    grid, _ = room
    pts = drl.PlanarLocalizer(grid).map_points()
    assert pts.dtype == np.float32 and pts.ndim == 2 and pts.shape[1] == 2 and len(pts) > 500
    assert pts[:, 0].min() > -0.1 and pts[:, 0].max() < 8.1


def test_update_releases_the_gil_while_it_runs(room):
    """Another Python thread keeps running while update() works on a large cloud. With the GIL
    held it could run at most one switch interval (5 ms) inside the call and then wait for the
    rest of it: the largest gap between its statements would be nearly the whole call."""
    grid, shape = room
    localizer = drl.PlanarLocalizer(grid)
    localizer.set_pose(TRUE_PATH[0])
    points = scan(shape, *TRUE_PATH[0])
    large = np.tile(np.c_[points, np.zeros(len(points))], (4000, 1)).astype(np.float32)
    window = {}

    def work():
        window["start"] = time.perf_counter()
        window["report"] = localizer.update(large, None, 0.0)
        window["end"] = time.perf_counter()

    stamps = []
    worker = threading.Thread(target=work)
    worker.start()
    while worker.is_alive():
        stamps.append(time.perf_counter())
    worker.join()
    assert window["report"].points_in == len(large)
    start, end = window["start"], window["end"]
    inside = [start] + [s for s in stamps if start < s < end] + [end]
    largest_gap = max(b - a for a, b in zip(inside, inside[1:]))
    assert largest_gap < 0.5 * (end - start), "the other thread stood still for %.1f of %.1f ms" % (
        1e3 * largest_gap, 1e3 * (end - start))
