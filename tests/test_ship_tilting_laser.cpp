// ship_interior_corner end to end on the first part of the bag (the robot waits, then climbs
// onto the pallet): bag -> dataset -> tilted scans assembled into sweeps with per-beam de-skew
// -> 6 DoF tracking against ship_interior_corner_slam.pcd -> the tracker's ground truth.
// The whole bag is run by tools/drl_track_tilting_laser (docs/tilting_laser.md).
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <drl/adapters/pcl_io.hpp>
#include <drl/eval/hand_eye_alignment.hpp>
#include <drl/eval/tracker_evaluation.hpp>
#include <drl/eval/trajectory_evaluation.hpp>
#include <drl/replay/dataset.hpp>
#include <drl/replay/tilting_laser_tracking.hpp>
#include <drl/replay/tracker_trajectory.hpp>
#include <fstream>

#include "test_support.hpp"

namespace test_ship_tilting_laser {

namespace {

// 80 s of bag time: 30 s standing (the tilt parked, then sweeping), the climb onto the pallet
// at 45-55 s and 25 s on it; 1.1 s to convert, 16 sweeps.
constexpr double kDuration = 80.0;

std::string shipDataset(const std::string& bag) {
  static std::string dir;
  if (!dir.empty()) return dir;
  if (std::system("/usr/bin/python3 -c 'import rosbag' 2>/dev/null") != 0) return "";
  const auto out = drl::test::scratchDir("ship_tilting_laser") / "dataset";
  const std::string cmd = "/usr/bin/python3 " DRL_SOURCE_DIR "/tools/rosbag_to_dataset '" + bag +
                          "' '" + out.string() +
                          "' --scan-topic /guardian/laser_tilt_front --duration " +
                          std::to_string(kDuration) + " > /dev/null";
  if (std::system(cmd.c_str()) != 0) return "";
  dir = out.string();
  return dir;
}

}  // namespace

TEST_CASE(
    "ship_interior_corner: tilting laser tracked in 6 DoF onto the pallet without being lost") {
  DRL_REQUIRE_SHARED(bag,
                     "datasets/ship_interior_corner/climbing_up_and_down_palette_facing_door.bag");
  DRL_REQUIRE_SHARED(map_path, "datasets/ship_interior_corner/ship_interior_corner_slam.pcd");
  DRL_REQUIRE_SHARED(gt_path,
                     "datasets/ship_interior_corner/climbing_up_and_down_palette_facing_door.traj");
  const std::string dir = shipDataset(bag);
  if (dir.empty()) {
    WARN("SKIPPED: python3-rosbag is not available to convert the bag");
    return;
  }
  const drl::Dataset data = drl::readDataset(dir);
  drl::TransformBuffer tf;
  data.fillTransformBuffer(tf);
  drl::TiltingLaserTrackingConfig cfg;
  cfg.tracking.max_time = 1e9;  // no wall-time limit: results must not depend on the load
  cfg.recovery.max_time = 1e9;
  drl::TiltingLaserLocalizer loc =
      drl::makeTiltingLaserLocalizer(drl::loadPointCloudFile(map_path), cfg);

  drl::Trajectory estimate;
  std::size_t updates = 0;
  const auto summary =
      drl::replayTiltingLaser(data, tf, loc, cfg, drl::makePose3(2.6, -1.0, 0.0, 0.0, 0.0, 0.0),
                              [&](const drl::TiltingLaserUpdate& u) {
                                ++updates;
                                REQUIRE(drl::isFinite(u.report.pose));
                                if (u.report.accepted())
                                  estimate.push_back({u.report.stamp, u.report.pose});
                              });
  INFO("sweeps " << summary.sweeps << ": tracking " << summary.counts[0] << ", recovered "
                 << summary.counts[1] << ", rejected " << summary.counts[3] << ", lost "
                 << summary.counts[4]);
  REQUIRE(summary.sweeps >= 14);  // one per 4.8 s stroke once the tilt moves
  CHECK_FALSE(summary.ever_lost);
  // The first sweep is the parked tilt (a single plane of beams, which cannot fix 6 DoF) and
  // the second starts 9 cm / 4 degrees off the given initial pose; from then on every stroke.
  CHECK(estimate.size() + 2 >= updates);

  // The robot stands still for the first 30 s (odometry and ground truth agree): the poses of
  // successive strokes, up and down, must agree to the Hokuyo's +-3 cm and the ~1 degree by
  // which a 3 cm error tilts the few-metre-wide corner.
  const double t0 = data.scans.at(cfg.scan_topic).front().stamp;
  std::vector<drl::Pose3> still;
  for (const auto& p : estimate) {
    if (p.stamp < t0 + 30.0) still.push_back(p.pose);
  }
  REQUIRE(still.size() >= 3);
  for (const auto& p : still) {
    CHECK((p.translation() - still.front().translation()).norm() < 0.05);
    CHECK(drl::degrees(drl::rotationAngle(p.linear().transpose() * still.front().linear())) < 2.0);
  }

  // Against the tracker's ground truth: its clock origin is unknown and it
  // follows a marker, not the base, so the comparison fits the rigid transform between the
  // frames and the marker-to-base offset (drl/eval/hand_eye_alignment.hpp).
  // Started at the first scan, the tracker's clock is within 2 s of the scans': the robot
  // starts moving 29.6 s after the first scan by odometry and 31.4 s by the tracker (1 cm),
  // and the whole bag's search gives 1.0 s. On this 80 s part a wide search finds wrong
  // minima (5 s, 16 s) where the long standing still overlaps the motion differently.
  const drl::eval::TrackerEvaluation tracked =
      drl::eval::evaluateAgainstTracker(estimate, drl::readTrackerTrajectory(gt_path), t0, 3.0);
  const drl::eval::EvaluationResult& e = tracked.rigid;
  const std::vector<drl::Pose3>& est = tracked.estimate;
  const std::vector<drl::Pose3>& ref = tracked.tracker;
  REQUIRE(est.size() >= 10);
  const auto h = drl::eval::alignHandEye(est, ref);
  // Rotation changes do not depend on the frames or on the marker's mounting: compare the
  // angle each pose turned from the first.
  double sum_sq = 0.0;
  for (std::size_t k = 0; k < est.size(); ++k) {
    const double a_est = drl::rotationAngle(est.front().linear().transpose() * est[k].linear());
    const double a_gt = drl::rotationAngle(ref.front().linear().transpose() * ref[k].linear());
    sum_sq += (a_est - a_gt) * (a_est - a_gt);
  }
  const double rel_rms = std::sqrt(sum_sq / static_cast<double>(est.size()));
  INFO("time offset " << e.time_offset << " s; rigid: translation mean " << e.translation.mean * 1e3
                      << " mm; with marker offset: translation mean " << h.translation.mean * 1e3
                      << " mm, median " << h.translation.median * 1e3 << " mm, max "
                      << h.translation.max * 1e3 << " mm, rotation mean "
                      << drl::degrees(h.rotation.mean) << " deg; relative rotation angle rms "
                      << drl::degrees(rel_rms) << " deg");
  // The robot pitches ~15 degrees onto the pallet; odometry has no pitch, so a 4.8 s stroke
  // assembled during the climb is smeared by the pitch change within it. Bounds: the median
  // position within 5 cm (twice the laser's noise), and the turned angle within 5 degrees rms
  // (a third of the pitch change).
  CHECK(h.translation.median < 0.05);
  CHECK(drl::degrees(rel_rms) < 5.0);
}

TEST_CASE(
    "hand-eye alignment recovers the frame and the marker offset, and tracker .traj files read") {
  // A robot turning and pitching, seen through a marker 1 m up and 0.3 m back.
  const drl::Pose3 A = drl::makePose3(2.0, -0.5, 0.3, 0.2, -0.1, 1.2);
  const drl::Pose3 X = drl::makePose3(0.3, 0.1, -1.0, 0.5, 0.3, -2.0);
  std::vector<drl::Pose3> gt, est;
  for (int i = 0; i < 40; ++i) {
    const double s = 0.1 * i;
    const drl::Pose3 g = drl::makePose3(0.3 * s, 0.1 * std::sin(s), 0.05 * s, 0.1 * std::sin(2 * s),
                                        0.25 * std::sin(s), 0.4 * std::cos(0.7 * s));
    gt.push_back(g);
    est.push_back(A * g * X);
  }
  const auto h = drl::eval::alignHandEye(est, gt);
  CHECK(h.lever_axes == 3);
  CHECK(h.translation.max < 1e-6);
  CHECK(h.rotation.max < 1e-6);
  CHECK((h.body.translation() - X.translation()).norm() < 1e-6);
  // A rigid alignment alone cannot absorb the lever arm.
  std::vector<Eigen::Vector3d> src, dst;
  for (std::size_t i = 0; i < gt.size(); ++i) {
    src.push_back(gt[i].translation());
    dst.push_back(est[i].translation());
  }
  const drl::Pose3 rigid = drl::eval::alignRigid3d(src, dst);
  double worst = 0;
  for (std::size_t i = 0; i < gt.size(); ++i)
    worst = std::max(worst, (rigid * src[i] - dst[i]).norm());
  CHECK(worst > 0.05);
  CHECK_THROWS_AS(drl::eval::alignHandEye({est[0], est[1]}, {gt[0], gt[1]}), drl::Error);

  const auto dir = drl::test::scratchDir("tracker_trajectory");
  const std::string path = (dir / "t.traj").string();
  {
    std::ofstream f(path);
    f << "80061, 817.6564,-717.8373,-288.9203, 178.2, 33.1, 143.6\n";
    f << "120055, 817.6331,-717.5479,-289.1200, 0, 90, -90\n";
  }
  const drl::Trajectory t = drl::readTrackerTrajectory(path);
  REQUIRE(t.size() == 2);
  CHECK(t[0].stamp == Approx(0.080061));
  CHECK(t[1].stamp - t[0].stamp == Approx(0.039994));
  CHECK(t[0].pose.translation().x() == Approx(0.8176564));
  CHECK(t[1].pose.isApprox(drl::makePose3(0.8176331, -0.7175479, -0.2891200, 0.0,
                                          drl::radians(90.0), drl::radians(-90.0))));
  {
    std::ofstream f(path);
    f << "1, 2, 3\n";
  }
  CHECK_THROWS_AS(drl::readTrackerTrajectory(path), drl::Error);
}

}  // namespace test_ship_tilting_laser
