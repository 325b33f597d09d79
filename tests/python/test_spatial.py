"""drl.SpatialLocalizer and drl.align on a synthetic 3D room."""
import math

import numpy as np
import pytest

import drl
from scenes import pose6, room_points_3d, transform


def rotation_angle(m):
    return math.acos(max(-1.0, min(1.0, (np.trace(m[:3, :3]) - 1.0) / 2.0)))


def view(room, base_in_map, sensor_in_base, rng, keep=3000):
    """Points of the room seen from a sensor (sensor frame): a random subset with 2 mm noise."""
    idx = rng.choice(len(room), size=keep, replace=False)
    sensor_in_map = base_in_map @ sensor_in_base
    pts = transform(room[idx], np.linalg.inv(sensor_in_map))
    return pts + rng.normal(0.0, 0.002, pts.shape)


@pytest.mark.parametrize("offset", [(0.0, 0.0, 0.0), (512345.0, 5412345.0, 250.0)],
                         ids=["local", "utm"])
def test_tracks_in_a_room_also_at_utm_coordinates(offset):
    """A float64 map 5 000 km from its origin keeps millimetres (map origin in double)."""
    room = room_points_3d(offset=offset)
    localizer = drl.SpatialLocalizer(room)
    sensor_in_base = pose6(0.1, 0.0, 0.4, 0.0, 0.2, 0.0)
    truth = pose6(3.0 + offset[0], 2.0 + offset[1], 0.2 + offset[2], 0.02, -0.01, 0.4)
    start = truth @ pose6(0.06, -0.04, 0.02, 0.0, 0.01, 0.03)
    localizer.set_pose(start, 0.0)
    rng = np.random.default_rng(3)
    for k in range(5):
        moved = truth @ pose6(0.02 * k, 0.0, 0.0, 0.0, 0.0, 0.005 * k)
        r = localizer.update(view(room, moved, sensor_in_base, rng), None, 0.1 * k,
                             sensor_pose=sensor_in_base)
        assert r.accepted, r.status
    error = np.linalg.inv(moved) @ r.pose
    assert np.linalg.norm(error[:3, 3]) < 0.005
    assert rotation_angle(error) < math.radians(0.3)
    assert r.covariance.shape == (6, 6)
    points, origin = localizer.map_points()
    assert points.dtype == np.float32 and points.shape[1] == 3
    # Points are kept in float relative to the map origin (double): together they are the map.
    assert np.abs(points.astype(np.float64).min(0) + origin - room.min(0)).max() < 0.05
    assert np.abs(points.astype(np.float64).max(0) + origin - room.max(0)).max() < 0.05


def test_spatial_input_layouts():
    room = room_points_3d()
    localizer = drl.SpatialLocalizer(room.astype(np.float32))
    truth = pose6(3.0, 2.0, 1.0, 0.0, 0.0, 0.3)
    localizer.set_pose(truth)
    pts = view(room, truth, np.eye(4), np.random.default_rng(5)).astype(np.float32)
    localizer.update(pts, None, 0.0)
    assert localizer.last_input_copied is False
    localizer.update(np.asfortranarray(pts), None, 0.1)
    assert localizer.last_input_copied is True


@pytest.mark.parametrize("method, limit_m, limit_deg", [
    ("point_to_plane", 0.002, 0.1),
    # Point-to-point stops in the regular 5 cm grid's local minimum 1.1 degrees off (rmse
    # 24 mm, measured); point-to-plane slides along the planes to the truth.
    ("point_to_point", 0.005, 1.5),
    ("gicp", 0.003, 0.15),
    ("ndt", 0.02, 0.5),
])
def test_align_recovers_a_known_motion(method, limit_m, limit_deg):
    # A 4 m cube room: in the 6 x 4 x 2.5 m room every method converges to the truth too, but
    # the result is flagged degenerate (the weakest normalised direction has less than 1 % of
    # the strongest: min_information_ratio), see test_align_reports_degeneracy.
    room = room_points_3d(size=(4.0, 4.0, 4.0), spacing=0.05)
    centre = pose6(2.0, 2.0, 1.5, 0.0, 0.0, 0.0)
    truth = centre @ pose6(0.12, -0.08, 0.05, 0.02, -0.03, 0.08)  # source in the target frame
    rng = np.random.default_rng(11)
    source = transform(room[rng.choice(len(room), 4000, replace=False)], np.linalg.inv(truth))
    result = drl.align(room, source, centre, method=method, max_correspondence_distance=0.5,
                       max_iterations=100)
    assert result.termination in ("converged", "error_plateau", "max_iterations"), result
    error = np.linalg.inv(truth) @ result.transform
    assert np.linalg.norm(error[:3, 3]) < limit_m, (method, error[:3, 3])
    assert math.degrees(rotation_angle(error)) < limit_deg
    assert result.iterations >= 1 and result.correspondences > 1000
    assert result.information.shape == (6, 6)
    if method in ("point_to_plane", "gicp"):
        assert result.rmse < 0.001  # the source is a subset of the target's points


def test_align_reports_degeneracy_and_its_threshold_can_be_set():
    room = room_points_3d(spacing=0.04)
    centre = pose6(3.0, 2.0, 1.2, 0.0, 0.0, 0.0)
    truth = centre @ pose6(0.12, -0.08, 0.05, 0.02, -0.03, 0.08)
    rng = np.random.default_rng(11)
    source = transform(room[rng.choice(len(room), 4000, replace=False)], np.linalg.inv(truth))
    strict = drl.align(room, source, centre)
    assert strict.termination == "degenerate" and not strict.converged
    relaxed = drl.align(room, source, centre, min_information_ratio=1e-3)
    assert relaxed.converged
    assert np.linalg.norm(relaxed.transform[:3, 3] - truth[:3, 3]) < 0.001
    # A single plane constrains three of six directions: degenerate whatever the threshold.
    plane = room[room[:, 2] == 0.0]
    flat = drl.align(plane, transform(plane, np.linalg.inv(pose6(0.1, 0.1, 0, 0, 0, 0))),
                     min_information_ratio=1e-6)
    assert flat.termination == "degenerate"


def test_align_accepts_float32_and_a_guess():
    room = room_points_3d(size=(4.0, 4.0, 4.0), spacing=0.05).astype(np.float32)
    truth = pose6(0.3, 0.1, 0.0, 0.0, 0.0, 0.2)
    source = transform(room[::3].astype(np.float64), np.linalg.inv(truth)).astype(np.float32)
    guess = pose6(0.25, 0.12, 0.0, 0.0, 0.0, 0.17)
    result = drl.align(room, source, guess)
    assert result.converged
    assert np.linalg.norm(result.transform[:3, 3] - truth[:3, 3]) < 0.002
