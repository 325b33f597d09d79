"""Fixtures of drl's Python tests (run by ctest: tests/CMakeLists.txt sets PYTHONPATH to the
built module and DRL_LOCALIZE / DRL_SHARED_DIR / DRL_SOURCE_DIR)."""
import os
import subprocess
from pathlib import Path

import pytest

SOURCE_DIR = Path(os.environ.get("DRL_SOURCE_DIR", Path(__file__).resolve().parents[2]))
SHARED_DIR = Path(os.environ.get("DRL_SHARED_DIR", SOURCE_DIR.parent / "shared"))

JARVIS_BAG = SHARED_DIR / "datasets/jarvis/jarvis_circular_path_fast.bag"
JARVIS_MAP = SHARED_DIR / "datasets/jarvis/i-108_10mm.yaml"
JARVIS_SCAN_TOPIC = "/driver_laser_navigation/laser_scan"
JARVIS_INITIAL_POSE = (14.937, 6.079, 3.110)  # the README's


def shared_or_skip(path):
    if not path.exists():
        pytest.skip("SKIPPED: shared dataset file %s is absent" % path)
    return path


@pytest.fixture(scope="session")
def jarvis_dataset(tmp_path_factory):
    """The Jarvis circular-path bag converted once per test session by tools/rosbag_to_dataset."""
    bag = shared_or_skip(JARVIS_BAG)
    shared_or_skip(JARVIS_MAP)
    if subprocess.run(["/usr/bin/python3", "-c", "import rosbag"],
                      capture_output=True).returncode != 0:
        pytest.skip("SKIPPED: python3-rosbag is not available to convert the bag")
    out = tmp_path_factory.mktemp("jarvis") / "dataset"
    subprocess.run(["/usr/bin/python3", str(SOURCE_DIR / "tools/rosbag_to_dataset"), str(bag),
                    str(out), "--ground-truth-topic", "/pose_ground_truth"],
                   check=True, capture_output=True)
    return out


@pytest.fixture(scope="session")
def drl_localize():
    path = os.environ.get("DRL_LOCALIZE")
    if not path or not Path(path).exists():
        pytest.skip("SKIPPED: DRL_LOCALIZE does not name the built drl_localize")
    return path
