// drl::PlanarNodeCore, the ROS-free logic of drl_node: messages in arrival order give exactly
// the poses of drl_localize's offline replay (the Jarvis bag, and a simulated robot with two
// lasers); scans wait for their transforms and are dropped, counted, when none come; the
// queue, bad scans, bad transforms and edges into the map frame are handled without a crash.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <drl/compiled/configured_planar_localizers.hpp>
#include <drl/eval/trajectory_evaluation.hpp>
#include <drl/node/planar_node_core.hpp>
#include <drl/replay/dataset.hpp>
#include <drl/replay/scan_replay.hpp>
#include <drl/sim/dataset_simulator.hpp>
#include <drl/sim/synthetic_map.hpp>
#include <drl/sim/trajectory_generator.hpp>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "jarvis_recording.hpp"

namespace test_node_core {

namespace {

struct Accepted {
  double stamp;
  drl::Pose3 pose;
};

/// drl_localize's replay: ScanReplay + the configured localizer, initial pose at scan 0.
std::vector<Accepted> offline(const drl::Dataset& data, const std::vector<std::string>& topics,
                              const drl::OccupancyGrid& grid, const drl::PlanarPipelineConfig& c,
                              const std::optional<drl::Pose3>& initial) {
  drl::ScanAssemblyConfig ac = c.assembly;
  ac.target_frame = "base_footprint";
  ac.fixed_frame = "odom";
  drl::ScanReplay replay(data, topics, ac);
  drl::RuntimePlanarLocalizer localizer(grid, c);
  if (initial) localizer.visit([&](auto& l) { l.setPose(*initial, replay.scan(0).stamp); });
  std::vector<Accepted> out;
  for (std::size_t k = 0; k < replay.size(); ++k) {
    const auto in = replay.inputIfCovered(k);
    if (!in) continue;
    localizer.visit([&](auto& l) {
      l.map_updater.setNoReturnBeams(*in->no_return_ends);
      const drl::UpdateReport r = l.update(*in->cloud, in->odometry, in->stamp);
      if (r.accepted()) out.push_back({r.stamp, r.pose});
    });
  }
  return out;
}

/// The same data as messages: every transform at its stamp, every scan when it was received
/// (the bag's receive time; simulated scans when their last beam was measured), in time order,
/// processing after each message as drl_node does.
struct Online {
  std::vector<Accepted> accepted;
  std::size_t updates = 0;
  bool map_to_odom_consistent = true;  // map_to_odom * odometry == pose for accepted poses
  bool map_to_odom_for_every_accepted = true;
  drl::NodeCounters counters;
  std::size_t queued_at_end = 0;  // scans still waiting for transforms when the data ended
};

Online online(const drl::Dataset& data, const std::vector<std::string>& topics,
              const drl::OccupancyGrid& grid, const drl::PlanarPipelineConfig& c,
              const std::optional<drl::Pose3>& initial) {
  drl::PlanarNodeCore core(grid, c, drl::NodeConfig{}, topics.size());
  if (initial) core.setInitialPose(*initial);
  struct Event {
    double time;
    int kind;  // 0 transform, 1 scan
    std::size_t laser, index;
  };
  std::vector<Event> events;
  for (std::size_t i = 0; i < data.transforms.size(); ++i)
    events.push_back({data.transforms[i].stamp, 0, 0, i});
  for (std::size_t l = 0; l < topics.size(); ++l) {
    const auto& scans = data.scans.at(topics[l]);
    for (std::size_t i = 0; i < scans.size(); ++i) {
      const double t = scans[i].receive_time > 0.0 ? scans[i].receive_time : scans[i].endTime();
      events.push_back({t, 1, l, i});
    }
  }
  std::stable_sort(events.begin(), events.end(),
                   [](const Event& a, const Event& b) { return a.time < b.time; });
  Online out;
  for (const Event& e : events) {
    if (e.kind == 0) {
      const drl::TransformSample& s = data.transforms[e.index];
      core.addTransform(s.parent, s.child, s.stamp, s.transform, s.is_static);
    } else {
      core.addScan(e.laser, data.scans.at(topics[e.laser])[e.index], e.time);
    }
    core.process([&](const drl::NodeUpdate& u) {
      ++out.updates;
      if (!u.report.accepted()) return;
      out.accepted.push_back({u.report.stamp, u.report.pose});
      if (!u.map_to_odom) {
        out.map_to_odom_for_every_accepted = false;
        return;
      }
      const drl::Pose3 again = *u.map_to_odom * u.odometry;
      if (!again.isApprox(u.report.pose, 1e-9)) out.map_to_odom_consistent = false;
      // Stamps near 1.4e9 s: a double resolves 0.24 us there.
      if (!(std::abs(u.map_to_odom_stamp - u.report.stamp - 0.1) < 1e-6))
        out.map_to_odom_consistent = false;
    });
  }
  out.counters = core.counters();
  out.queued_at_end = core.queued();
  return out;
}

void requireSamePoses(const std::vector<Accepted>& a, const std::vector<Accepted>& b) {
  REQUIRE(a.size() == b.size());
  double worst = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    REQUIRE(a[k].stamp == b[k].stamp);
    worst = std::max(worst, (a[k].pose.matrix() - b[k].pose.matrix()).cwiseAbs().maxCoeff());
  }
  INFO("largest difference of a pose matrix entry: " << worst);
  CHECK(worst == 0.0);  // the same computation on the same input: bit-identical
}

}  // namespace

TEST_CASE("node core: the Jarvis bag as messages gives drl_localize's poses") {
  const auto jarvis = drl::test::loadJarvisCircularPathFast("node_core");
  if (!jarvis) return;
  const std::vector<std::string> topics = {"/driver_laser_navigation/laser_scan"};
  const drl::PlanarPipelineConfig c;
  for (const bool with_initial_pose : {true, false}) {
    INFO((with_initial_pose ? "initial pose" : "global start"));
    std::optional<drl::Pose3> initial;
    if (with_initial_pose) initial = drl::toPose3(drl::makePose2(14.937, 6.079, 3.110));
    const auto reference = offline(jarvis->data, topics, jarvis->grid, c, initial);
    const Online node = online(jarvis->data, topics, jarvis->grid, c, initial);
    CHECK(reference.size() >= 200);
    requireSamePoses(node.accepted, reference);
    CHECK(node.map_to_odom_for_every_accepted);
    CHECK(node.map_to_odom_consistent);
    // The bag's odom -> map edges are ignored (the node's own map frame), never a loop.
    CHECK(node.counters.transforms_ignored == 204);
    CHECK(node.counters.transforms_invalid == 0);
    // The last scan ends after the last odometry sample: dropped, as the replay skips it.
    CHECK(node.counters.scans_processed == node.updates);
    CHECK(node.updates + node.counters.scans_dropped_uncovered + node.queued_at_end == 204);
    CHECK(node.updates == 203);
  }
}

namespace {

/// A robot driving a 1 m circle in the synthetic room for `duration` s, with the front laser
/// (and the rear one).
struct SimulatedRoom {
  drl::OccupancyGrid grid = drl::sim::makeSyntheticRoom(0.05);
  drl::Pose2 start;
  drl::Dataset data;
};

SimulatedRoom simulatedRoom(double duration, bool two_lasers = false) {
  drl::sim::SimulationConfig sim;
  sim.duration = duration;
  if (two_lasers) sim.lasers = {drl::sim::frontLaser(), drl::sim::rearLaser()};
  const drl::sim::TrajectoryGenerator motion(drl::sim::circleCurve(1.0),
                                             drl::makePose2(3.2, 4.0, 0.0), drl::sim::SpeedLimits{},
                                             sim.duration);
  SimulatedRoom room;
  room.start = motion.startPose();
  room.data = drl::sim::simulateDataset(room.grid, drl::sim::motionOf(motion), sim);
  return room;
}

/// Tracking only: the tests give the pose.
drl::PlanarPipelineConfig withoutGlobalStage() {
  drl::PlanarPipelineConfig c;
  c.global.method = drl::PlanarGlobalMethod::None;
  return c;
}

drl::LaserScan firstScan(const drl::Dataset& data) { return data.scans.at("/scan").front(); }

}  // namespace

TEST_CASE("node core: two simulated lasers merged as the replay merges them") {
  const SimulatedRoom room = simulatedRoom(6.0, true);
  const std::vector<std::string> topics = {"/scan", "/scan_back"};
  const drl::PlanarPipelineConfig c = withoutGlobalStage();
  const auto start = drl::toPose3(room.start);
  const auto reference = offline(room.data, topics, room.grid, c, start);
  const Online node = online(room.data, topics, room.grid, c, start);
  CHECK(reference.size() >= 40);  // 6 s of an 8 Hz laser
  requireSamePoses(node.accepted, reference);
  CHECK(node.map_to_odom_consistent);
  CHECK(node.counters.scans_invalid == 0);
}

TEST_CASE(
    "node core: scans wait for their transforms, and are dropped with a reason when none come") {
  const SimulatedRoom room = simulatedRoom(4.0);
  const drl::Dataset& data = room.data;
  const drl::OccupancyGrid& grid = room.grid;
  const drl::PlanarPipelineConfig c = withoutGlobalStage();
  drl::NodeConfig nc;
  nc.max_queued_scans = 3;
  drl::PlanarNodeCore core(grid, c, nc);
  core.setInitialPose(drl::toPose3(room.start));
  std::size_t updates = 0;
  const auto count = [&](const drl::NodeUpdate&) { ++updates; };
  const auto& scans = data.scans.at("/scan");

  SECTION("no transform yet: the scans queue, then all are processed in order") {
    for (std::size_t k = 0; k < 3; ++k) core.addScan(0, scans[k + 1], 0.0);
    CHECK(core.process(count) == 0);
    CHECK(core.queued() == 3);
    for (const auto& t : data.transforms)
      core.addTransform(t.parent, t.child, t.stamp, t.transform, t.is_static);
    CHECK(core.process(count) == 3);
    CHECK(core.queued() == 0);
    CHECK(core.pose().has_value());
  }
  SECTION("a full queue drops its oldest scan, counted") {
    for (std::size_t k = 0; k < 5; ++k) core.addScan(0, scans[k + 1], 0.0);
    CHECK(core.queued() == 3);
    CHECK(core.counters().scans_dropped_queue_full == 2);
    CHECK(core.counters().last_problem.find("queue is full") != std::string::npos);
  }
  SECTION("a scan the odometry never covers is dropped once newer transforms are well past it") {
    // Odometry only from 1 s after the scan on: the scan can never be assembled.
    const drl::LaserScan early = scans[2];
    for (const auto& t : data.transforms) {
      if (t.is_static || t.stamp > early.endTime() + 0.5)
        core.addTransform(t.parent, t.child, t.stamp, t.transform, t.is_static);
      if (!t.is_static && t.stamp > early.endTime() + 0.6) break;
    }
    core.addScan(0, early, 0.0);
    CHECK(core.process(count) == 0);
    CHECK(core.queued() == 1);  // newest transform only 0.6 s past it: still waiting
    for (const auto& t : data.transforms)
      if (!t.is_static && t.stamp > early.endTime() + 0.6)
        core.addTransform(t.parent, t.child, t.stamp, t.transform, false);
    CHECK(core.process(count) == 0);
    CHECK(core.queued() == 0);
    CHECK(core.counters().scans_dropped_uncovered == 1);
    CHECK(core.counters().last_problem.find("dropped the scan") != std::string::npos);
    CHECK(updates == 0);
  }
  SECTION("malformed scans and transforms are counted, never processed or crashed on") {
    drl::LaserScan bad = firstScan(data);
    bad.angle_increment = std::numeric_limits<float>::quiet_NaN();
    core.addScan(0, bad, 0.0);
    bad = firstScan(data);
    bad.intensities.assign(3, 1.0f);
    core.addScan(0, bad, 0.0);
    bad = firstScan(data);
    bad.time_increment = 0.5f;  // beams over minutes
    core.addScan(0, bad, 0.0);
    CHECK(core.counters().scans_invalid == 3);
    CHECK(core.queued() == 0);
    drl::Pose3 nan = drl::Pose3::Identity();
    nan(0, 3) = std::numeric_limits<double>::quiet_NaN();
    CHECK_FALSE(core.addTransform("odom", "base_footprint", 100.0, nan, false));
    CHECK(core.counters().transforms_invalid == 1);
    // Someone else's map -> odom, or odom -> map: edges into the node's map frame are ignored.
    CHECK_FALSE(core.addTransform("odom", "map", 100.0, drl::Pose3::Identity(), false));
    CHECK_FALSE(core.addTransform("/world", "/map", 100.0, drl::Pose3::Identity(), true));
    CHECK_FALSE(core.addTransform("map", "odom", 100.0, drl::Pose3::Identity(), false));
    CHECK(core.counters().transforms_ignored == 3);
    // A loop in the tree is refused.
    CHECK(core.addTransform("odom", "base_footprint", 100.0, drl::Pose3::Identity(), false));
    CHECK_FALSE(core.addTransform("base_footprint", "odom", 100.0, drl::Pose3::Identity(), false));
    CHECK_THROWS_AS(core.setInitialPose(nan), drl::Error);
  }
}

TEST_CASE("node core: the updated grid is handed out at most every map_publish_period") {
  const SimulatedRoom room = simulatedRoom(6.0);
  const auto run = [&](drl::MapUpdateMode mode, double period) {
    drl::PlanarPipelineConfig c = withoutGlobalStage();
    c.map_update.mode = mode;
    drl::NodeConfig nc;
    nc.map_publish_period = period;
    drl::PlanarNodeCore core(room.grid, c, nc);
    core.setInitialPose(drl::toPose3(room.start));
    for (const auto& t : room.data.transforms)
      core.addTransform(t.parent, t.child, t.stamp, t.transform, t.is_static);
    std::vector<double> stamps;
    bool current = true, sized = true;
    for (const drl::LaserScan& scan : room.data.scans.at("/scan")) {
      core.addScan(0, scan, 0.0);
      core.process([&](const drl::NodeUpdate& u) {
        CHECK(u.updated_cloud == nullptr);
        if (!u.updated_grid) return;
        stamps.push_back(u.report.stamp);
        const drl::OccupancyGrid now = core.localizer().visit(
            [](const auto& l) { return l.map_updater.currentGrid(l.map()); });
        if (u.updated_grid->cells != now.cells) current = false;
        if (u.updated_grid->width != room.grid.width || u.updated_grid->height != room.grid.height)
          sized = false;
      });
    }
    CHECK(current);
    CHECK(sized);
    CHECK(core.counters().maps_published == stamps.size());
    for (std::size_t k = 1; k < stamps.size(); ++k) CHECK(stamps[k] - stamps[k - 1] >= period);
    return stamps.size();
  };
  // 6 s of an 8 Hz laser, every accepted scan updating the occupancy grid: one grid a second.
  const std::size_t grids = run(drl::MapUpdateMode::Occupancy, 1.0);
  CHECK(grids >= 5);
  CHECK(grids <= 7);
  CHECK(run(drl::MapUpdateMode::Occupancy, 0.0) == 0);  // never
  CHECK(run(drl::MapUpdateMode::None, 1.0) == 0);       // nothing changes
}

TEST_CASE("node core: the transform history stays bounded on a long run") {
  const drl::OccupancyGrid grid = drl::sim::makeSyntheticRoom(0.05);
  const drl::PlanarPipelineConfig c = withoutGlobalStage();
  drl::NodeConfig nc;
  nc.transform_history = 2.0;
  drl::PlanarNodeCore core(grid, c, nc);
  for (int k = 0; k < 2000; ++k) {  // 40 s of odometry at 50 Hz
    core.addTransform("odom", "base_footprint", 0.02 * k,
                      drl::toPose3(drl::makePose2(0.01 * k, 0.0, 0.0)), false);
    core.process([](const drl::NodeUpdate&) {});
  }
  const auto [first, last] = core.transforms().timeRange("base_footprint");
  CHECK(last == Approx(39.98));
  CHECK(first >= last - 2.0 - 0.02 - 1e-9);
  CHECK(first <= last - 2.0 + 1e-9);  // the sample just before the window is kept
}

TEST_CASE("node core: a clock reset (time jumps back 100 s) while the robot drives on") {
  const SimulatedRoom room = simulatedRoom(6.0);
  const drl::Dataset& data = room.data;
  drl::PlanarNodeCore core(room.grid, withoutGlobalStage(), drl::NodeConfig{});
  core.setInitialPose(drl::toPose3(room.start));
  const drl::Trajectory truth = drl::eval::sortedByStamp(data.ground_truth);
  int accepted_before = 0, accepted_after = 0, scans_after = 0, wrong = 0;
  bool after = false;
  const auto sink = [&](const drl::NodeUpdate& u) {
    if (!u.report.accepted()) return;
    (after ? accepted_after : accepted_before) += 1;
    const double t = u.report.stamp + (after ? 0.0 : -100.0);  // the data's own time
    const auto gt = drl::eval::interpolateAt(truth, t, 1.0);
    REQUIRE(gt);
    wrong += (gt->translation() - u.report.pose.translation()).norm() > 0.05;
  };
  // The first 3 s of the run stamped 100 s later than recorded, then the rest as recorded:
  // the same motion, continuous, with the clock set back by 100 s at 3 s.
  const auto play = [&](double from, double to, double offset) {
    std::size_t next_scan = 0;
    const auto& scans = data.scans.at("/scan");
    for (const drl::TransformSample& s : data.transforms) {
      if (!s.is_static && (s.stamp < from || s.stamp >= to)) continue;
      while (next_scan < scans.size() && scans[next_scan].endTime() <= s.stamp) {
        drl::LaserScan scan = scans[next_scan++];
        if (scan.stamp < from || scan.stamp >= to) continue;
        scan.stamp += offset;
        scans_after += after;
        core.addScan(0, scan, scan.endTime());
        core.process(sink);
      }
      core.addTransform(s.parent, s.child, s.stamp + (s.is_static ? 0.0 : offset), s.transform,
                        s.is_static);
      core.process(sink);
    }
  };
  const double start = data.scans.at("/scan").front().stamp;
  play(-1e9, start + 3.0, 100.0);
  after = true;
  play(start + 3.0, 1e9, 0.0);
  INFO("accepted " << accepted_before << " before, " << accepted_after << " / " << scans_after
                   << " after the reset; " << core.counters().last_problem);
  CHECK(accepted_before >= 20);
  CHECK(core.counters().clock_resets == 1);
  // Before, every scan after the reset was dropped (its transforms were forgotten as older than
  // the history kept); now all but the first scans of the new timeline are localized.
  CHECK(accepted_after >= scans_after - 3);
  CHECK(wrong == 0);
}

}  // namespace test_node_core

namespace test_node_core {

namespace {

/// Ground-truth position at time t (linear between the two samples around it).
Eigen::Vector3d truthAt(const drl::Trajectory& gt, double t) {
  const auto after = std::lower_bound(
      gt.begin(), gt.end(), t, [](const drl::StampedPose& p, double v) { return p.stamp < v; });
  REQUIRE(after != gt.begin());
  REQUIRE(after != gt.end());
  const auto before = std::prev(after);
  const double w = (t - before->stamp) / (after->stamp - before->stamp);
  return (1.0 - w) * before->pose.translation() + w * after->pose.translation();
}

}  // namespace

TEST_CASE(
    "node core: an initial pose with a stamp is carried along the odometry to the next scan") {
  const SimulatedRoom room = simulatedRoom(5.0);
  const drl::Dataset& data = room.data;
  const auto& scans = data.scans.at("/scan");
  const std::size_t k0 = 20;
  // The pose is given for a time half a second before the scan it is applied at, as when
  // someone clicks in RViz while the robot drives.
  const drl::Trajectory& gt = data.ground_truth;
  const auto given = std::min_element(gt.begin(), gt.end(), [&](const auto& a, const auto& b) {
    return std::abs(a.stamp - (scans[k0].stamp - 0.5)) <
           std::abs(b.stamp - (scans[k0].stamp - 0.5));
  });
  const Eigen::Vector3d truth_at_scan = truthAt(gt, scans[k0].stamp);
  INFO("driven in between: " << (truth_at_scan - given->pose.translation()).norm() << " m");
  REQUIRE((truth_at_scan - given->pose.translation()).norm() > 0.1);

  const auto firstGuess = [&](bool with_stamp) {
    drl::PlanarNodeCore core(room.grid, withoutGlobalStage(), drl::NodeConfig{});
    for (const auto& t : data.transforms)
      core.addTransform(t.parent, t.child, t.stamp, t.transform, t.is_static);
    if (with_stamp) {
      core.setInitialPose(given->pose, given->stamp);
    } else {
      core.setInitialPose(given->pose);
    }
    core.addScan(0, scans[k0], 0.0);
    std::optional<drl::Pose3> guess;
    core.process([&](const drl::NodeUpdate& u) { guess = u.report.guess; });
    REQUIRE(guess);
    return guess->translation();
  };
  const double carried = (firstGuess(true) - truth_at_scan).norm();
  const double as_given = (firstGuess(false) - truth_at_scan).norm();
  INFO("start of the first update from the truth: carried " << carried << " m, as given "
                                                            << as_given << " m");
  CHECK(carried < 0.02);  // what the odometry drifts in half a second
  CHECK(as_given > 0.1);
}

}  // namespace test_node_core
