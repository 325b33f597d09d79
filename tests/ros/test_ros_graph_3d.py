#!/usr/bin/env python3
"""drl_node in 6 DoF in a real ROS 1 graph (ctest "ros: drl_node on simulated depth clouds"):
a simulated Kinect flying over the ASL arena map (drl_simulate_depth, with odometry) is written
to a bag as sensor_msgs/PointCloud2 and /tf, played with `rosbag play --clock` while the graph
runs on simulated time (/use_sim_time), and the poses drl_node publishes are scored against
drl_localize_3d's offline result on the same data (the same number, within 1 mm and 1 mrad).
map -> odom must be on /tf for every accepted pose. A second run with a map update
(map_update.mode points-full on the parameter server) must publish the updated map on
map_updated as a PointCloud2 in the map frame. Everything started is stopped at the end.

    test_ros_graph_3d.py DRL_NODE DRL_LOCALIZE_3D DRL_SIMULATE_DEPTH SHARED_DIR SCRATCH_DIR

Exit codes: 0 passed, 1 failed, 77 skipped (ROS, python3-rosbag or the arena map missing).
"""
import math
import os
import struct
import subprocess
import sys
import types

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from test_ros_graph import (map_to_odom_recorder, play_through_node, require_ros,  # noqa: E402
                            ros_test_node, run_test, skip)

CLOUD_TOPIC = "/camera/depth/points"
FRAMES = "45"  # 1.5 s at 30 Hz
PARAMS = ["_base_frame_id:=camera_link"]


def read_tum(path):
    rows = []
    for line in open(path):
        if line.strip():
            rows.append(tuple(map(float, line.split())))
    return rows


def quat_angle(a, b):
    """Angle (rad) between the rotations of two quaternions (x, y, z, w): normalized first (a
    TUM file's 9 decimals leave the norm 1e-9 off, which acos of the raw dot product reads as
    a 1e-4 rad rotation), then from the chord between them, well conditioned for small angles."""
    na, nb = math.sqrt(sum(x * x for x in a)), math.sqrt(sum(x * x for x in b))
    sign = 1.0 if sum(x * y for x, y in zip(a, b)) >= 0 else -1.0  # q and -q: the same rotation
    chord = math.sqrt(sum((x / na - sign * y / nb) ** 2 for x, y in zip(a, b)))
    return 4.0 * math.asin(min(1.0, chord / 2.0))


def write_bag(dataset, bag_path):
    """The simulated dataset as a ROS bag: /tf_static and /tf from tf.txt, the cloud stream as
    unorganized PointCloud2 (float32 x y z), at their stamps."""
    import rosbag
    import rospy
    from geometry_msgs.msg import TransformStamped
    from sensor_msgs.msg import PointCloud2, PointField
    from tf2_msgs.msg import TFMessage

    def stamp(text):
        sec, nsec = text.split(".")
        return rospy.Time(int(sec), int(nsec))

    with rosbag.Bag(bag_path, "w") as bag:
        for line in open(os.path.join(dataset, "tf.txt")):
            if line.startswith("#") or not line.strip():
                continue
            f = line.split()
            t = TransformStamped()
            t.header.stamp = stamp(f[0])
            t.header.frame_id, t.child_frame_id = f[1], f[2]
            (t.transform.translation.x, t.transform.translation.y,
             t.transform.translation.z) = map(float, f[3:6])
            (t.transform.rotation.x, t.transform.rotation.y, t.transform.rotation.z,
             t.transform.rotation.w) = map(float, f[6:10])
            topic = "/tf_static" if f[10] == "1" else "/tf"
            bag.write(topic, TFMessage([t]), t.header.stamp)
        stream = os.path.join(dataset, "clouds", CLOUD_TOPIC.lstrip("/").replace("/", "."))
        for line in open(os.path.join(stream, "index.txt")):
            if line.startswith("#") or not line.strip():
                continue
            st, frame, name, count = line.split()[:4]
            data = open(os.path.join(stream, name), "rb").read()
            n = int(count)
            assert data[:8] == b"DRLCLOUD" and struct.unpack_from("<Q", data, 24)[0] == n
            m = PointCloud2()
            m.header.stamp = stamp(st)
            m.header.frame_id = frame
            m.height, m.width = 1, n
            m.fields = [PointField(name, 4 * k, PointField.FLOAT32, 1)
                        for k, name in enumerate("xyz")]
            m.is_bigendian, m.point_step, m.row_step, m.is_dense = False, 12, 12 * n, True
            m.data = data[32:32 + 12 * n]
            bag.write(CLOUD_TOPIC, m, m.header.stamp)


def run_node(graph, name, node, map_file, initial_pose, extra, rospy, msgs, rate="1"):
    """One node run over the bag played at `rate` times real time; returns (poses [(stamp, x,
    y, z, qx, qy, qz, qw)], map -> odom stamps, updated maps [(frame, points)], the node's
    summary line)."""
    poses, map_to_odom, maps = [], [], []

    def on_pose(m):
        p, q = m.pose.pose.position, m.pose.pose.orientation
        poses.append((m.header.stamp.to_sec(), p.x, p.y, p.z, q.x, q.y, q.z, q.w))

    def on_map(m):
        maps.append((m.header.frame_id, m.width * m.height))

    subs = [rospy.Subscriber("/amcl_pose", msgs.PoseWithCovarianceStamped, on_pose, queue_size=1000),
            rospy.Subscriber("/tf", msgs.TFMessage, map_to_odom_recorder(map_to_odom),
                             queue_size=10000)]
    map_sub = rospy.Subscriber("/map_updated", msgs.PointCloud2, on_map, queue_size=100)
    x, y, z, roll, pitch, yaw = initial_pose
    command = [node, "cloud:=" + CLOUD_TOPIC, "_map_file:=" + map_file,
               "_initial_pose_x:=%r" % x, "_initial_pose_y:=%r" % y, "_initial_pose_z:=%r" % z,
               "_initial_pose_roll:=%r" % roll, "_initial_pose_pitch:=%r" % pitch,
               "_initial_pose_a:=%r" % yaw] + PARAMS + extra
    try:
        summary = play_through_node(graph, name, command, [CLOUD_TOPIC, "/tf", "/tf_static"],
                                    subs, ["--clock", "-d", "1", "-r", rate,
                                           os.environ["DRL_TEST_BAG"]])
    finally:
        for s in subs + [map_sub]:
            s.unregister()
    return poses, map_to_odom, maps, summary


def main(node, localize, simulate, shared, scratch):
    map_file = os.path.join(shared, "datasets/asl_arena/flying_arena_map.ply")
    if not os.path.exists(map_file):
        skip("the shared ASL arena map is absent (%s)" % map_file)
    require_ros(("rosbag", "sensor_msgs.msg"))  # the bag is written here (python3-sensor-msgs)
    os.makedirs(scratch, exist_ok=True)

    # The data and the offline reference.
    dataset = os.path.join(scratch, "depth")
    subprocess.run([simulate, dataset, "--map", map_file, "--frames", FRAMES, "--resolution",
                    "160x120", "--odometry"], check=True, capture_output=True)
    initial = None
    for line in open(os.path.join(dataset, "simulation.txt")):
        if line.startswith("initial_pose "):
            initial = tuple(map(float, line.split()[1:7]))
    assert initial, "simulation.txt has no initial_pose"
    reference_tum = os.path.join(scratch, "reference.tum")
    # The prepared map's cache, in the scratch directory (not next to the shared map):
    # drl_localize_3d writes it, the first node loads it.
    map_cache = os.path.join(scratch, "arena.drlcache")
    if os.path.exists(map_cache):
        os.remove(map_cache)
    subprocess.run([localize, "--dataset", dataset, "--map", map_file, "--initial-pose",
                    " ".join("%r" % v for v in initial), "--trajectory", reference_tum, "--quiet",
                    "--map-cache", map_cache],
                   check=True, capture_output=True)
    reference = read_tum(reference_tum)
    bag_path = os.path.join(scratch, "depth.bag")
    write_bag(dataset, bag_path)

    # Simulated time: the node's clock is the bag's /clock (a recording's usual replay).
    with ros_test_node(scratch, bag_path, "drl_ros_graph_3d_test",
                       use_sim_time=True) as (graph, master, rospy):
        from geometry_msgs.msg import PoseWithCovarianceStamped
        from sensor_msgs.msg import PointCloud2
        from tf2_msgs.msg import TFMessage

        msgs = types.SimpleNamespace(PoseWithCovarianceStamped=PoseWithCovarianceStamped,
                                     TFMessage=TFMessage, PointCloud2=PointCloud2)

        poses, map_to_odom, maps, summary = run_node(graph, "drl_node_3d", node, map_file,
                                                     initial, ["_map_cache:=" + map_cache],
                                                     rospy, msgs)
        print("6 DoF: " + summary)
        assert "map cache loaded" in graph.log("drl_node_3d"), "drl_node did not load the cache"
        print("6 DoF: drl_node published %d poses, drl_localize_3d wrote %d" %
              (len(poses), len(reference)))
        assert len(reference) >= int(FRAMES) - 1, "drl_localize_3d accepted only %d" % len(reference)
        assert len(poses) == len(reference), "a different number of poses"
        worst_stamp = worst_position = worst_angle = 0.0
        for a, b in zip(poses, reference):
            worst_stamp = max(worst_stamp, abs(a[0] - b[0]))
            worst_position = max(worst_position, math.dist(a[1:4], b[1:4]))
            worst_angle = max(worst_angle, quat_angle(a[4:8], b[4:8]))
        print("6 DoF: largest differences: stamp %.3g s, position %.3g m, rotation %.3g rad" %
              (worst_stamp, worst_position, worst_angle))
        assert worst_stamp < 1e-6 and worst_position <= 1e-3 and worst_angle <= 1e-3
        published = set(round(t, 6) for t in map_to_odom)
        missing = [p[0] for p in poses if round(p[0] + 0.1, 6) not in published]
        print("6 DoF: %d map -> odom transforms, %d accepted poses without one" %
              (len(map_to_odom), len(missing)))
        assert not missing, "map -> odom missing for stamps %s" % missing[:3]
        assert not maps, "a map published without a map update"

        # With a map update on the parameter server: the updated map on map_updated.
        master.setParam("/drl_node/parameters", {"map_update": {"mode": "points-full"}})
        # At half speed: every update also grows the map and each 0.5 s publishes it from the
        # same callback thread, and on the shared CI machine that fell behind the 30 Hz clouds
        # and roscpp's subscriber queue dropped two of them (publishing in simulated time, the
        # maps per second of data stay the same).
        poses, _, maps, summary = run_node(graph, "drl_node_3d_map_update", node, map_file,
                                           initial, ["_map_publish_period:=0.5",
                                                     "_map_cache:=none"], rospy, msgs,
                                           rate="0.5")
        print("6 DoF with a map update: " + summary)
        print("6 DoF with a map update: %d poses, %d maps on map_updated (points: %s)" %
              (len(poses), len(maps), [n for _, n in maps]))
        assert len(poses) >= int(FRAMES) - 1
        assert 1 <= len(maps) <= 4, "expected one map each 0.5 s of the 1.5 s of data"
        assert all(frame == "map" for frame, _ in maps)
        assert all(n >= 38144 for _, n in maps), "the map has fewer points than the map file"
    return 0


if __name__ == "__main__":
    run_test(main, __doc__)
