// The global stage inside the pipeline (paper section 2.3): starting without a pose, and
// relocalizing a kidnapped robot. The global search is branch and bound over the grid
// (drl/global/branch_and_bound_2d.hpp); every hypothesis is refined, validated and ranked
// against its best distinct rival before a pose is accepted.
#include <catch2/catch.hpp>
#include <cmath>
#include <drl/adapters/yaml_occupancy_grid.hpp>
#include <drl/eval/trajectory_evaluation.hpp>
#include <drl/global/branch_and_bound_2d.hpp>
#include <drl/pipeline/planar_localizer.hpp>
#include <drl/replay/dataset.hpp>
#include <drl/replay/scan_replay.hpp>
#include <drl/sim/dataset_simulator.hpp>
#include <drl/sim/synthetic_map.hpp>
#include <drl/sim/trajectory_generator.hpp>
#include <optional>
#include <string>
#include <vector>

#include "jarvis_recording.hpp"
#include "test_support.hpp"

namespace test_global_localization {

namespace {

using GlobalLocalizer =
    drl::PlanarLocalizer<drl::PointToLine, drl::PointToPoint, drl::BranchAndBound2D>;

/// Default parameters without wall-time limits: results must not depend on the machine's load.
drl::PlanarPipelineConfig untimedConfig() {
  drl::PlanarPipelineConfig c;
  c = drl::test::withoutWallTimeLimits(c);  // results must not depend on load
  return c;
}

double translationError(const drl::Pose3& a, const drl::Pose3& b) {
  return (a.translation() - b.translation()).head<2>().norm();
}
double rotationError(const drl::Pose3& a, const drl::Pose3& b) {
  return std::abs(drl::normalizeAngle(drl::yawOf(a) - drl::yawOf(b)));
}

}  // namespace

TEST_CASE("Jarvis without an initial pose: the global stage starts it, tracking runs through") {
  const auto jarvis = drl::test::loadJarvisCircularPathFast("global_localization_jarvis");
  if (!jarvis) return;
  const auto& [data, grid] = *jarvis;
  const drl::PlanarPipelineConfig cfg = untimedConfig();
  drl::ScanReplay replay(data, {"/driver_laser_navigation/laser_scan"}, cfg.assembly);
  GlobalLocalizer loc = drl::makePlanarLocalizer<GlobalLocalizer>(grid, cfg);
  REQUIRE_FALSE(loc.hasPose());

  // Ground truth in the map frame (datasets README: static correction, 0.135 s latency).
  const drl::Trajectory gt = drl::eval::sortedByStamp(data.ground_truth);
  const drl::Pose3 correction_inv = drl::test::jarvisGroundTruthCorrection().inverse();
  auto truthAt = [&](double stamp) -> std::optional<drl::Pose3> {
    const auto g = drl::eval::interpolateAt(gt, stamp - 0.135, 0.5);
    if (!g) return std::nullopt;
    return correction_inv * *g;
  };

  drl::Trajectory estimate;
  std::optional<drl::UpdateReport> first;
  std::size_t updates = 0, lost = 0, relocalized = 0;
  for (std::size_t k = 0; k < replay.size(); ++k) {
    const std::optional<drl::ReplayInput> in = replay.inputIfCovered(k);
    if (!in) continue;  // the last scan ends after the last transform
    // Start at the first scan the ground truth covers, so the first pose can be scored.
    if (!first && !truthAt(in->stamp)) continue;
    const drl::UpdateReport r = loc.update(*in->cloud, in->odometry, in->stamp);
    ++updates;
    REQUIRE(drl::isFinite(r.pose));
    lost += r.status == drl::Status::Lost;
    relocalized += r.status == drl::Status::Relocalized;
    if (!r.accepted()) continue;
    if (!first) first = r;
    estimate.push_back({in->stamp, r.pose});
  }
  REQUIRE(first.has_value());
  const drl::Pose3 truth = *truthAt(first->stamp);
  const double et = translationError(first->pose, truth), er = rotationError(first->pose, truth);
  WARN("Jarvis without a prior: first pose ("
       << drl::toString(first->status) << ", " << first->global.distinct
       << " distinct hypotheses, best / rival " << first->global.best_over_rival << ") off by "
       << et * 1e3 << " mm, " << drl::degrees(er) << " deg; " << estimate.size() << "/" << updates
       << " updates accepted");
  CHECK(first->status == drl::Status::Relocalized);
  CHECK(first->global.ran);
  CHECK_FALSE(first->ambiguous());
  CHECK(et <= 0.05);
  CHECK(drl::degrees(er) <= 2.0);

  // Then tracking as in the 3 DoF tests (tests/test_jarvis_tracking.cpp), from this start.
  drl::eval::EvaluationOptions eo;
  eo.gt_correction = drl::test::jarvisGroundTruthCorrection();
  eo.gt_time_offset = -0.135;
  const auto e = drl::eval::evaluate(estimate, data.ground_truth, eo);
  INFO("translation mean " << e.translation.mean * 1e3 << " mm, rotation mean "
                           << drl::degrees(e.rotation.mean) << " deg");
  CHECK(e.translation.mean <= 0.011);
  CHECK(drl::degrees(e.rotation.mean) <= 0.50);
  CHECK(static_cast<double>(estimate.size()) >= 0.99 * static_cast<double>(updates));
  CHECK(lost == 0);
  CHECK(relocalized == 1);  // only the start: tracking never needed the global stage again
}

namespace {

/// A simulated run in the synthetic room: a 1 m circle around `center`.
struct SimulatedRun {
  drl::Dataset data;
  drl::Pose2 start;
};

SimulatedRun simulateCircle(const drl::OccupancyGrid& grid, const Eigen::Vector2d& center,
                            std::uint64_t seed, double duration) {
  const drl::sim::TrajectoryGenerator motion(drl::sim::circleCurve(1.0),
                                             drl::makePose2(center.x(), center.y(), 0.0),
                                             drl::sim::SpeedLimits{}, duration);
  drl::sim::SimulationConfig sim;
  sim.seed = seed;
  return {drl::sim::simulateDataset(grid, drl::sim::motionOf(motion), sim), motion.startPose()};
}

}  // namespace

TEST_CASE("kidnapped robot: carried 5 m between two updates, loss detected and relocalized") {
  // Two runs of the same motion around centres 5 m apart; the robot drives the first one and
  // is carried, between two scans, to the same point of the second. Its wheel odometry does
  // not see the carrying: after the kidnap the localizer gets the second run's odometry
  // re-anchored to continue the first's, so there is no odometry jump to give it away.
  const drl::OccupancyGrid grid = drl::sim::makeSyntheticRoom(0.05);
  const Eigen::Vector2d center_a(3.2, 4.0), center_b(8.2, 4.0);
  const double duration = 14.0;
  const SimulatedRun a = simulateCircle(grid, center_a, 11, duration);
  const SimulatedRun b = simulateCircle(grid, center_b, 12, duration);
  const drl::PlanarPipelineConfig cfg = untimedConfig();
  drl::ScanReplay replay_a(a.data, {"/scan"}, cfg.assembly);
  drl::ScanReplay replay_b(b.data, {"/scan"}, cfg.assembly);
  REQUIRE(replay_a.size() == replay_b.size());
  const std::size_t n = replay_a.size() - 1;  // the last scan may end after the last transform
  const std::size_t kidnap = n / 3;

  const drl::Trajectory gt_a = drl::eval::sortedByStamp(a.data.ground_truth);
  const drl::Trajectory gt_b = drl::eval::sortedByStamp(b.data.ground_truth);

  GlobalLocalizer loc = drl::makePlanarLocalizer<GlobalLocalizer>(grid, cfg);
  loc.setPose(drl::toPose3(a.start), replay_a.scan(0).stamp);

  drl::Pose3 odom_anchor = drl::Pose3::Identity();  // odometry_a(kidnap) * odometry_b(kidnap)^-1
  double kidnap_stamp = 0.0;
  std::optional<double> lost_stamp, relocalized_stamp;
  std::size_t wrong_valid = 0, accepted_after = 0, accepted_before = 0;
  double max_error_before = 0.0, max_error_after_relocalization = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const bool carried = k >= kidnap;
    drl::ReplayInput in = carried ? replay_b.input(k) : replay_a.input(k);
    if (k == kidnap) {
      const drl::ReplayInput before = replay_a.input(k);
      odom_anchor = before.odometry * in.odometry.inverse(Eigen::Isometry);
      kidnap_stamp = in.stamp;
      const auto pa = drl::eval::interpolateAt(gt_a, in.stamp, 0.5);
      const auto pb = drl::eval::interpolateAt(gt_b, in.stamp, 0.5);
      REQUIRE((pa && pb));
      CHECK(translationError(*pa, *pb) >= 4.99);  // carried 5 m
    }
    const drl::Pose3 odometry = carried ? drl::Pose3(odom_anchor * in.odometry) : in.odometry;
    const drl::UpdateReport r = loc.update(*in.cloud, odometry, in.stamp);
    REQUIRE(drl::isFinite(r.pose));
    CHECK((r.input_flags & drl::kInputOdometryJump) == 0);

    const auto truth = drl::eval::interpolateAt(carried ? gt_b : gt_a, in.stamp, 0.5);
    REQUIRE(truth.has_value());
    const double et = translationError(r.pose, *truth);
    const double er = rotationError(r.pose, *truth);
    if (!carried) {
      CHECK(r.accepted());
      accepted_before += r.accepted();
      max_error_before = std::max(max_error_before, et);
      continue;
    }
    // Declared lost = the global stage runs (it runs only without a pose or when lost).
    if (r.global.ran && !lost_stamp) lost_stamp = in.stamp;
    if (!r.accepted()) continue;
    ++accepted_after;
    const bool right = et <= 0.10 && er <= drl::radians(3.0);
    if (!right) {
      ++wrong_valid;
      UNSCOPED_INFO("update " << k << " (" << drl::toString(r.status) << "): wrong pose accepted, "
                              << et << " m, " << drl::degrees(er) << " deg off");
    }
    if (right && r.status == drl::Status::Relocalized && !relocalized_stamp) {
      relocalized_stamp = in.stamp;
    }
    if (relocalized_stamp)
      max_error_after_relocalization = std::max(max_error_after_relocalization, et);
  }
  INFO("kidnapped at " << kidnap_stamp << " s; lost at "
                       << (lost_stamp ? *lost_stamp - kidnap_stamp : -1.0)
                       << " s after, relocalized "
                       << (relocalized_stamp ? *relocalized_stamp - kidnap_stamp : -1.0)
                       << " s after; " << wrong_valid << " wrong poses accepted");
  CHECK(accepted_before == kidnap);
  CHECK(max_error_before <= 0.02);
  REQUIRE(lost_stamp.has_value());
  REQUIRE(relocalized_stamp.has_value());
  CHECK(*lost_stamp <= *relocalized_stamp);
  CHECK(*relocalized_stamp - kidnap_stamp <= 3.0);
  CHECK(wrong_valid <= 3);
  CHECK(max_error_after_relocalization <= 0.02);  // tracking resumed from the global result
  // After the relocalization nearly every update is a valid, correct pose again.
  const double resumed_scans = (replay_b.scan(n - 1).stamp - *relocalized_stamp) / 0.125;
  CHECK(static_cast<double>(accepted_after) >= 0.95 * resumed_scans);
  WARN("kidnapped robot: loss detected "
       << (lost_stamp ? *lost_stamp - kidnap_stamp : -1.0) << " s and relocalized "
       << *relocalized_stamp - kidnap_stamp << " s after the kidnap; " << wrong_valid
       << " wrong poses accepted");
}

TEST_CASE("clearPose: the next update relocalizes from nothing") {
  const drl::OccupancyGrid grid = drl::sim::makeSyntheticRoom(0.05);
  const SimulatedRun a = simulateCircle(grid, Eigen::Vector2d(3.2, 4.0), 21, 3.0);
  const drl::PlanarPipelineConfig cfg = untimedConfig();
  drl::ScanReplay replay(a.data, {"/scan"}, cfg.assembly);
  GlobalLocalizer loc = drl::makePlanarLocalizer<GlobalLocalizer>(grid, cfg);
  // A wrong initial pose 2 m off: tracking rejects it; clearPose() hands over to the global stage.
  loc.setPose(drl::toPose3(drl::makePose2(5.2, 2.0, 1.0)), replay.scan(0).stamp);
  drl::UpdateReport r =
      loc.update(*replay.input(1).cloud, replay.input(1).odometry, replay.scan(1).stamp);
  CHECK_FALSE(r.accepted());
  loc.clearPose();
  CHECK_FALSE(loc.hasPose());
  const drl::ReplayInput in = replay.input(2);
  r = loc.update(*in.cloud, in.odometry, in.stamp);
  REQUIRE(r.status == drl::Status::Relocalized);
  const auto truth =
      drl::eval::interpolateAt(drl::eval::sortedByStamp(a.data.ground_truth), in.stamp, 0.5);
  REQUIRE(truth.has_value());
  CHECK(translationError(r.pose, *truth) <= 0.02);
  CHECK(rotationError(r.pose, *truth) <= drl::radians(0.5));
}

}  // namespace test_global_localization
