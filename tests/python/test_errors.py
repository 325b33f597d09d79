"""Bad input from Python raises the Python exception that names the argument, never crashes."""
import numpy as np
import pytest

import drl
from scenes import room_grid, room_points_3d


@pytest.fixture(scope="module")
def localizer():
    grid, _ = room_grid()
    loc = drl.PlanarLocalizer(grid)
    loc.set_pose((2.0, 2.5, 0.0))
    return loc


@pytest.mark.parametrize("points, error, words", [
    (np.zeros((10, 3), dtype=np.int32), TypeError, ["points", "float32 or float64", "int32"]),
    (np.zeros((10, 4)), ValueError, ["points", "(N, 2) or (N, 3)", "(10, 4)"]),
    (np.zeros(30), ValueError, ["points", "(30,)"]),
    (np.zeros((2, 3, 3)), ValueError, ["points"]),
    ("a string", TypeError, ["points", "str"]),
    ([[1.0, 2.0, "x"]], ValueError, []),  # NumPy's own conversion error
    (None, TypeError, ["points", "NoneType"]),
])
def test_bad_points(localizer, points, error, words):
    with pytest.raises(error) as e:
        localizer.update(points, None, 0.0)
    for w in words:
        assert w in str(e.value)


@pytest.mark.parametrize("odometry, error, words", [
    (np.eye(3), ValueError, ["odometry"]),
    (np.full((4, 4), np.nan), ValueError, ["odometry", "not finite"]),
    (np.diag([2.0, 1.0, 1.0, 1.0]), ValueError, ["odometry", "rigid"]),
    ("identity", TypeError, ["odometry"]),
])
def test_bad_odometry(localizer, odometry, error, words):
    with pytest.raises(error) as e:
        localizer.update(np.zeros((5, 3)), odometry, 0.0)
    for w in words:
        assert w in str(e.value)


def test_bad_pose():
    grid, _ = room_grid()
    loc = drl.PlanarLocalizer(grid)
    with pytest.raises(ValueError, match="pose"):
        loc.set_pose((1.0, 2.0))
    with pytest.raises(ValueError, match="pose"):
        loc.set_pose((1.0, float("nan"), 0.0))


def test_missing_files(tmp_path):
    with pytest.raises(FileNotFoundError) as e:
        drl.load_occupancy_grid(tmp_path / "nowhere.yaml")
    assert "nowhere.yaml" in str(e.value)
    with pytest.raises(FileNotFoundError):
        drl.PlanarLocalizer(str(tmp_path / "nowhere.yaml"))
    with pytest.raises(FileNotFoundError):
        drl.SpatialLocalizer(str(tmp_path / "nowhere.pcd"))
    with pytest.raises(FileNotFoundError):
        drl.Dataset(tmp_path / "no_dataset")
    grid, _ = room_grid()
    with pytest.raises(FileNotFoundError, match="config"):
        drl.PlanarLocalizer(grid, str(tmp_path / "params.yaml"))


def test_bad_map_file_names_the_file_and_key(tmp_path):
    bad = tmp_path / "map.yaml"
    bad.write_text("image: map.pgm\nresolution: -1\norigin: [0, 0, 0]\nnegate: 0\n"
                   "occupied_thresh: 0.65\nfree_thresh: 0.196\n")
    (tmp_path / "map.pgm").write_bytes(b"P5\n2 2\n255\n\x00\x00\x00\x00")
    with pytest.raises(drl.Error) as e:
        drl.load_occupancy_grid(bad)
    assert "map.yaml" in str(e.value) and "resolution" in str(e.value)
    assert isinstance(e.value, ValueError)


def test_bad_parameters_name_the_key(tmp_path):
    grid, _ = room_grid()
    with pytest.raises(drl.Error, match="no_such_key"):
        drl.PlanarLocalizer(grid, {"tracking": {"no_such_key": 1}})
    with pytest.raises(drl.Error, match="max_iterations"):
        drl.PlanarLocalizer(grid, {"tracking": {"icp": {"max_iterations": "many"}}})
    with pytest.raises(drl.Error, match="max_points"):
        drl.PlanarLocalizer(grid, {"preprocessing": {"max_points": 5_000_000_000}})
    with pytest.raises(TypeError, match="tracking"):
        drl.PlanarLocalizer(grid, {"tracking": {1: 2}})
    with pytest.raises(TypeError, match="preprocessing.max_points"):
        drl.PlanarLocalizer(grid, {"preprocessing": {"max_points": object()}})
    params = tmp_path / "params.yaml"
    params.write_text("tracking:\n  icp:\n    max_iterations: -3\n")
    with pytest.raises(drl.Error) as e:
        drl.PlanarLocalizer(grid, params)
    assert "params.yaml" in str(e.value) and "max_iterations" in str(e.value)
    with pytest.raises(ValueError, match="features"):
        drl.PlanarLocalizer(grid, {"global": {"method": "features"}})
    # A key the module cannot honour is refused, not ignored: it does not smooth maps.
    with pytest.raises(drl.Error, match="map.mls_radius"):
        drl.SpatialLocalizer(room_points_3d(), {"map": {"mls_radius": 0.05}})


def test_bad_grids():
    with pytest.raises(ValueError, match="cells"):
        drl.OccupancyGrid(np.zeros(10, dtype=np.int8), 0.05)
    with pytest.raises(ValueError, match="resolution"):
        drl.OccupancyGrid(np.zeros((3, 3), dtype=np.int8), 0.0)
    with pytest.raises(ValueError, match="-1"):
        drl.OccupancyGrid(np.full((3, 3), 120, dtype=np.int16), 0.05)
    with pytest.raises(drl.Error):
        drl.PlanarLocalizer(drl.OccupancyGrid(np.zeros((3, 3), dtype=np.int8), 0.05))  # no walls


def test_non_finite_maps_and_registration_inputs_are_refused():
    room = room_points_3d()
    bad = room.copy()
    bad[7, 1] = np.nan
    with pytest.raises(ValueError, match="map .*row 7"):
        drl.SpatialLocalizer(bad)
    with pytest.raises(ValueError, match="target .*row 7"):
        drl.align(bad, room[:100])
    with pytest.raises(ValueError, match="source .*row 7"):
        drl.align(room, bad)
    with pytest.raises(ValueError, match="source is empty"):
        drl.align(room, np.zeros((0, 3)))
    with pytest.raises(ValueError, match="method"):
        drl.align(room, room, method="magic")
    with pytest.raises(ValueError, match="max_correspondence_distance"):
        drl.align(room, room, max_correspondence_distance=-1.0)
    with pytest.raises(ValueError, match=r"\(N, 3\)"):
        drl.SpatialLocalizer(room[:, :2])
