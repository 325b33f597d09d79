#!/usr/bin/env python3
"""A real ROS 1 graph around drl_node (ctest "ros: drl_node on the Jarvis bag"): roscore, the
node, `rosbag play` of the Jarvis circular-path bag, the README's initial pose on /initialpose;
the poses the node publishes on amcl_pose are scored against drl_localize's offline result on
the same bag (within 1 mm, the same number), map -> odom must be on /tf for every accepted
pose, and without an initial pose the global stage must find the robot (again drl_localize's
poses). Everything started is stopped at the end, also when a check fails.

    test_ros_graph.py DRL_NODE DRL_LOCALIZE SOURCE_DIR SHARED_DIR SCRATCH_DIR

Exit codes: 0 passed, 1 failed, 77 skipped (ROS, the bag or python3-rosbag missing).
"""
import bisect
import contextlib
import importlib
import inspect
import math
import os
import re
import signal
import socket
import subprocess
import sys
import time
import types

SKIP = 77
SCAN_TOPIC = "/driver_laser_navigation/laser_scan"
INITIAL_POSE = (14.937, 6.079, 3.110)
RATE = "2"  # playback speed: the bag is 25.5 s


def skip(why):
    print("SKIPPED: " + why)
    sys.exit(SKIP)


def require_ros(modules=()):
    """Skips (exit 77, with the reason) unless roscore, rosbag, rospy, the message packages the
    tests use and `modules` are there."""
    for tool in ("roscore", "rosbag"):
        if subprocess.run(["which", tool], capture_output=True).returncode != 0:
            skip("%s is not installed (python3-roslaunch, python3-rosbag)" % tool)
    for module in ("rospy", "geometry_msgs.msg", "tf2_msgs.msg") + tuple(modules):
        try:
            importlib.import_module(module)
        except ImportError as e:
            skip("a ROS Python package is missing (%s)" % e)


def run_test(main, usage):
    """Calls main with the command line's arguments, one per parameter of main (else prints
    `usage` and exits 2). Exits with main's code, after "passed" when it is 0; a failed
    assertion prints FAILED and exits 1."""
    if len(sys.argv) - 1 != len(inspect.signature(main).parameters):
        print(usage)
        sys.exit(2)
    try:
        code = main(*sys.argv[1:])
    except AssertionError as e:
        print("FAILED: %s" % e)
        sys.exit(1)
    if code == 0:
        print("passed")
    sys.exit(code)


def free_port():
    with socket.socket() as s:
        s.bind(("localhost", 0))
        return s.getsockname()[1]


def read_tum(path):
    rows = []
    for line in open(path):
        if line.strip():
            v = list(map(float, line.split()))
            rows.append((v[0], v[1], v[2], 2.0 * math.atan2(v[6], v[7])))
    return rows


class Graph:
    """The processes of one test run, stopped in reverse order by close()."""

    def __init__(self, env, scratch):
        self.env, self.scratch, self.procs = env, scratch, []

    def start(self, name, cmd):
        log = open(os.path.join(self.scratch, name + ".log"), "w")
        p = subprocess.Popen(cmd, env=self.env, stdout=log, stderr=subprocess.STDOUT,
                             start_new_session=True)
        self.procs.append((name, p, log))
        return p

    def stop(self, p, timeout=15):
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGINT)
            try:
                p.wait(timeout)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait()

    def close(self):
        for _, p, log in reversed(self.procs):
            self.stop(p)
            log.close()

    def log(self, name):
        return open(os.path.join(self.scratch, name + ".log")).read()


def start_graph(scratch, bag, caller):
    """A private roscore on a free port, its environment set for this process and every child
    (ROS_MASTER_URI, logs under `scratch`, DRL_TEST_BAG=bag). Returns (graph, master); the
    caller closes the graph (it is closed here when roscore does not come up)."""
    port = free_port()
    env = dict(os.environ, ROS_MASTER_URI="http://localhost:%d" % port, ROS_HOSTNAME="localhost",
               ROS_HOME=os.path.join(scratch, "ros_home"), ROS_LOG_DIR=os.path.join(scratch, "ros_log"),
               DRL_TEST_BAG=bag)
    os.environ.update({k: env[k] for k in ("ROS_MASTER_URI", "ROS_HOSTNAME", "ROS_HOME",
                                           "ROS_LOG_DIR", "DRL_TEST_BAG")})
    graph = Graph(env, scratch)
    try:
        core = graph.start("roscore", ["roscore", "-p", str(port)])
        from rosgraph.masterapi import Master
        master = Master(caller)

        def online():
            try:
                return master.is_online()
            except Exception:
                return False
        wait_for("roscore", lambda: core.poll() is not None or online(), 60)
        assert core.poll() is None, "roscore exited: " + graph.log("roscore")
        return graph, master
    except BaseException:
        graph.close()
        raise


@contextlib.contextmanager
def ros_test_node(scratch, bag, name, use_sim_time=False):
    """start_graph, then this process as the ROS node `name` (with use_sim_time: the clock is the
    bag's /clock). Yields (graph, master, rospy); on leaving, rospy is shut down and the graph
    closed, also when an assertion failed."""
    graph, master = start_graph(scratch, bag, "/" + name)
    try:
        if use_sim_time:
            master.setParam("/use_sim_time", True)
        import rospy
        rospy.init_node(name, anonymous=True, disable_signals=True)
        yield graph, master, rospy
        rospy.signal_shutdown("done")
    finally:
        graph.close()


def wait_for(what, condition, timeout):
    end = time.time() + timeout
    while time.time() < end:
        if condition():
            return
        time.sleep(0.1)
    raise AssertionError("timed out after %.0f s waiting for %s" % (timeout, what))


def map_to_odom_recorder(stamps):
    """A /tf callback appending the stamp of every map -> odom transform to `stamps`."""
    def on_tf(m):
        for t in m.transforms:
            if t.header.frame_id.lstrip("/") == "map" and t.child_frame_id.lstrip("/") == "odom":
                stamps.append(t.header.stamp.to_sec())
    return on_tf


def play_through_node(graph, name, command, topics, subs, play, before_play=None):
    """Starts drl_node (`command`, named /drl_node), waits until it subscribes to `topics` and
    our subscribers `subs` are connected, calls before_play(), runs `rosbag play` with the
    arguments `play`, waits for the last messages and stops the node. Returns its summary
    line."""
    from rosgraph.masterapi import Master
    p = graph.start(name, command + ["__name:=drl_node"])
    master = Master("/drl_ros_graph_test_" + name)

    def subscribed():
        _, subscribers, _ = master.getSystemState()
        return set(topics) <= {t for t, nodes in subscribers if "/drl_node" in nodes}

    wait_for("drl_node to subscribe", lambda: p.poll() is not None or subscribed(), 120)
    assert p.poll() is None, "drl_node exited: " + graph.log(name)
    wait_for("our subscriptions to connect", lambda: all(s.get_num_connections() > 0 for s in subs), 20)
    if before_play:
        before_play()
    bag = graph.start(name + "_rosbag", ["rosbag", "play", "-q"] + play)
    bag.wait(180)
    assert bag.returncode == 0, "rosbag play failed: " + graph.log(name + "_rosbag")
    time.sleep(2.0)  # the last messages through the node
    graph.stop(p)
    summary = [l for l in graph.log(name).splitlines() if l.startswith("drl_node: ") and "processed" in l]
    assert p.returncode == 0, "drl_node exit code %s: %s" % (p.returncode, graph.log(name))
    return summary[-1] if summary else "(no summary line)"


def run_node(graph, name, node, map_file, map_cache, initial_pose, rospy, msgs):
    """One node run over the whole bag; returns (poses [(stamp, x, y, yaw)], map->odom stamps,
    the node's summary line)."""
    poses, map_to_odom = [], []

    def on_pose(m):
        q = m.pose.pose.orientation
        poses.append((m.header.stamp.to_sec(), m.pose.pose.position.x, m.pose.pose.position.y,
                      2.0 * math.atan2(q.z, q.w)))

    def send_initial_pose():
        if initial_pose is None:
            return
        pub = rospy.Publisher("/initialpose", msgs.PoseWithCovarianceStamped, queue_size=1,
                              latch=True)
        m = msgs.PoseWithCovarianceStamped()
        m.header.frame_id = "map"
        m.pose.pose.position.x, m.pose.pose.position.y = initial_pose[0], initial_pose[1]
        m.pose.pose.orientation.z = math.sin(initial_pose[2] / 2)
        m.pose.pose.orientation.w = math.cos(initial_pose[2] / 2)
        pub.publish(m)
        wait_for("drl_node to take the initial pose", lambda: "initial pose" in graph.log(name), 20)

    subs = [rospy.Subscriber("/amcl_pose", msgs.PoseWithCovarianceStamped, on_pose, queue_size=1000),
            rospy.Subscriber("/tf", msgs.TFMessage, map_to_odom_recorder(map_to_odom),
                             queue_size=10000)]
    try:
        summary = play_through_node(
            graph, name, [node, "scan:=" + SCAN_TOPIC, "_map_file:=" + map_file,
                          "_map_cache:=" + map_cache],
            [SCAN_TOPIC, "/tf", "/initialpose"], subs,
            ["-d", "2", "-r", RATE, os.environ["DRL_TEST_BAG"], "--topics", "/tf", SCAN_TOPIC],
            send_initial_pose)
    finally:
        for s in subs:
            s.unregister()
    return poses, map_to_odom, summary


def compare(label, node_poses, map_to_odom, reference):
    print("%s: drl_node published %d poses, drl_localize wrote %d" %
          (label, len(node_poses), len(reference)))
    assert len(reference) >= 200, "drl_localize accepted only %d poses" % len(reference)
    assert len(node_poses) == len(reference), label + ": a different number of poses"
    worst_position = worst_yaw = worst_stamp = 0.0
    for (s, x, y, a), (rs, rx, ry, ra) in zip(node_poses, reference):
        worst_stamp = max(worst_stamp, abs(s - rs))
        worst_position = max(worst_position, math.hypot(x - rx, y - ry))
        worst_yaw = max(worst_yaw, abs(math.remainder(a - ra, 2 * math.pi)))
    print("%s: largest differences: stamp %.3g s, position %.3g m, yaw %.3g rad" %
          (label, worst_stamp, worst_position, worst_yaw))
    assert worst_stamp < 1e-6 and worst_position <= 1e-3 and worst_yaw <= 1e-3, label
    # map -> odom, post-dated by transform_tolerance (0.1 s), for every accepted pose.
    published = sorted(map_to_odom)

    def has(t):
        k = bisect.bisect_left(published, t - 1e-6)
        return k < len(published) and published[k] <= t + 1e-6
    missing = [st for st, *_ in node_poses if not has(st + 0.1)]
    print("%s: %d map -> odom transforms, %d accepted poses without one" %
          (label, len(map_to_odom), len(missing)))
    assert not missing, label + ": map -> odom missing for stamps %s" % missing[:3]


def main(node, localize, source, shared, scratch):
    bag = os.path.join(shared, "datasets/jarvis/jarvis_circular_path_fast.bag")
    map_file = os.path.join(shared, "datasets/jarvis/i-108_10mm.yaml")
    if not os.path.exists(bag) or not os.path.exists(map_file):
        skip("the shared Jarvis bag or map is absent (%s)" % bag)
    require_ros()
    os.makedirs(scratch, exist_ok=True)

    # The offline reference: the bag converted, drl_localize with and without the initial pose.
    dataset = os.path.join(scratch, "dataset")
    subprocess.run([sys.executable, os.path.join(source, "tools/rosbag_to_dataset"), bag, dataset],
                   check=True, capture_output=True)
    references = {}
    # The prepared map's cache, in the scratch directory (not next to the shared map): the
    # first drl_localize run writes it, the second one and both nodes load it.
    map_cache = os.path.join(scratch, "jarvis.drlcache")
    if os.path.exists(map_cache):
        os.remove(map_cache)
    for label, pose in (("initial pose", INITIAL_POSE), ("global start", None)):
        tum = os.path.join(scratch, label.replace(" ", "_") + ".tum")
        cmd = [localize, "--dataset", dataset, "--map", map_file, "--scan-topic", SCAN_TOPIC,
               "--trajectory", tum, "--quiet", "--map-cache", map_cache]
        if pose:
            cmd += ["--initial-pose", " ".join(map(str, pose))]
        subprocess.run(cmd, check=True, capture_output=True)
        references[label] = read_tum(tum)

    with ros_test_node(scratch, bag, "drl_ros_graph_test") as (graph, _, rospy):
        from geometry_msgs.msg import PoseWithCovarianceStamped
        from tf2_msgs.msg import TFMessage
        msgs = types.SimpleNamespace(PoseWithCovarianceStamped=PoseWithCovarianceStamped,
                                     TFMessage=TFMessage)
        for label, pose in (("initial pose", INITIAL_POSE), ("global start", None)):
            name = "drl_node_" + label.replace(" ", "_")
            poses, map_to_odom, summary = run_node(graph, name, node, map_file, map_cache, pose,
                                                   rospy, msgs)
            print(label + ": " + summary)
            assert "map cache loaded" in graph.log(name), "drl_node did not load the map cache"
            compare(label, poses, map_to_odom, references[label])
            latency = re.search(r"median ([0-9.]+) ms, p95 ([0-9.]+) ms", summary)
            assert latency, "no latency in the summary"
    return 0


if __name__ == "__main__":
    run_test(main, __doc__)
