"""The Jarvis recording replayed from Python gives drl_localize's poses: the same pipeline,
the same parameters, the same scans (docs/python.md; the dataset README's bag)."""
import subprocess
import sys

import numpy as np
import pytest

import drl
from conftest import JARVIS_INITIAL_POSE, JARVIS_MAP, JARVIS_SCAN_TOPIC


def read_tum(path):
    rows = [list(map(float, line.split())) for line in open(path) if line.strip()]
    return np.array(rows).reshape(-1, 8)


def yaw_from_quaternion(qx, qy, qz, qw):
    return np.arctan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))


def python_replay(dataset_dir, initial_pose):
    dataset = drl.Dataset(dataset_dir)
    scans = drl.ScanReplay(dataset, JARVIS_SCAN_TOPIC)
    localizer = drl.PlanarLocalizer(str(JARVIS_MAP))
    if initial_pose is not None:
        localizer.set_pose(initial_pose, scans.scan_stamp(0))
    accepted = []
    for k in range(len(scans)):
        try:
            scan = scans.input(k)
        except drl.TransformError:
            continue
        r = localizer.update(scan["points"], scan["odometry"], scan["stamp"],
                             no_return_ends=scan["no_return_ends"])
        assert localizer.last_input_copied is False  # ScanReplay's arrays are read in place
        if r.accepted:
            accepted.append((scan["stamp"], r.pose))
    return accepted


@pytest.mark.parametrize("initial_pose", [JARVIS_INITIAL_POSE, None],
                         ids=["initial_pose", "global_start"])
def test_jarvis_replay_gives_drl_localize_poses(jarvis_dataset, drl_localize, tmp_path,
                                                initial_pose):
    tum = tmp_path / "drl_localize.tum"
    cmd = [drl_localize, "--dataset", str(jarvis_dataset), "--map", str(JARVIS_MAP),
           "--scan-topic", JARVIS_SCAN_TOPIC, "--trajectory", str(tum), "--quiet",
           "--map-cache", "none"]  # never a cache file next to the shared map
    if initial_pose is not None:
        cmd += ["--initial-pose", " ".join(map(str, initial_pose))]
    subprocess.run(cmd, check=True, capture_output=True)
    cpp = read_tum(tum)
    py = python_replay(jarvis_dataset, initial_pose)
    assert len(cpp) >= 200  # 203 of 204 scans in the README
    assert len(py) == len(cpp)
    stamps = np.array([s for s, _ in py])
    positions = np.array([p[:3, 3] for _, p in py])
    yaws = np.array([np.arctan2(p[1, 0], p[0, 0]) for _, p in py])
    # The TUM file holds 9 decimals: equal poses differ by at most its rounding (5e-10).
    assert np.abs(stamps - cpp[:, 0]).max() <= 1e-9
    assert np.abs(positions - cpp[:, 1:4]).max() <= 1e-9
    cpp_yaw = yaw_from_quaternion(*cpp[:, 4:8].T)
    assert np.abs(np.angle(np.exp(1j * (yaws - cpp_yaw)))).max() <= 1e-8


def test_dataset_contents(jarvis_dataset):
    dataset = drl.Dataset(jarvis_dataset)
    assert JARVIS_SCAN_TOPIC in dataset.scan_topics
    assert dataset.scan_count(JARVIS_SCAN_TOPIC) == 204
    stamps, poses = dataset.ground_truth
    assert len(stamps) == len(poses) > 100 and poses.shape[1:] == (4, 4)
    assert np.all(np.diff(stamps) >= 0)
    scans = drl.ScanReplay(dataset, [JARVIS_SCAN_TOPIC])
    first = None
    for k in range(len(scans)):
        try:
            first = scans.input(k)
            break
        except drl.TransformError:
            continue
    assert first is not None
    assert first["points"].dtype == np.float32 and first["points"].shape[1] == 3
    assert np.isfinite(first["points"]).all()
    with pytest.raises(ValueError, match="in order"):
        scans.input(0)
    with pytest.raises(IndexError):
        scans.input(len(scans))
    with pytest.raises(KeyError):
        dataset.scan_count("/no_topic")
    with pytest.raises(drl.Error, match="no_such_topic"):
        drl.ScanReplay(dataset, "/no_such_topic")


def test_example_script_writes_drl_localize_trajectory(jarvis_dataset, drl_localize, tmp_path):
    """examples/python/replay_dataset.py, as the README runs it."""
    from conftest import SOURCE_DIR
    ours, theirs = tmp_path / "python.tum", tmp_path / "drl_localize.tum"
    pose = " ".join(map(str, JARVIS_INITIAL_POSE))
    subprocess.run([drl_localize, "--dataset", str(jarvis_dataset), "--map", str(JARVIS_MAP),
                    "--scan-topic", JARVIS_SCAN_TOPIC, "--initial-pose", pose,
                    "--trajectory", str(theirs), "--quiet", "--map-cache", "none"], check=True,
                   capture_output=True)
    out = subprocess.run([sys.executable, str(SOURCE_DIR / "examples/python/replay_dataset.py"),
                          str(jarvis_dataset), str(JARVIS_MAP), "--scan-topic", JARVIS_SCAN_TOPIC,
                          "--initial-pose", *pose.split(), "--trajectory", str(ours)],
                         check=True, capture_output=True, text=True)
    a, b = read_tum(ours), read_tum(theirs)
    assert "%d of" % len(b) in out.stdout
    assert a.shape == b.shape
    assert np.abs(a[:, :4] - b[:, :4]).max() <= 1e-9
    # Quaternions: the same rotation (q and -q alike), to the file's 9 decimals.
    dots = np.abs((a[:, 4:] * b[:, 4:]).sum(1))
    assert np.abs(dots - 1.0).max() <= 1e-8
