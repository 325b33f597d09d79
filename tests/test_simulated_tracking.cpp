// The 3 DoF pipeline on simulated runs with exact ground truth (drl::sim): a NAV350-like laser
// (1440 beams, 8 Hz, each beam cast at its own time, 1 cm range noise), noisy wheel odometry,
// de-skewed assembly, tracking, validation; scored against the exact trajectory.
#include <catch2/catch.hpp>
#include <drl/eval/pose_consistency.hpp>
#include <drl/eval/trajectory_evaluation.hpp>
#include <drl/pipeline/planar_localizer.hpp>
#include <drl/replay/scan_replay.hpp>
#include <drl/sim/dataset_simulator.hpp>
#include <drl/sim/synthetic_map.hpp>
#include <drl/sim/trajectory_generator.hpp>

#include "test_support.hpp"

namespace test_simulated_tracking {

namespace {

using Localizer = drl::PlanarLocalizer<drl::PointToLine, drl::PointToPoint>;

struct Outcome {
  drl::eval::EvaluationResult evaluation;
  std::size_t scans = 0, accepted = 0, lost = 0;
  drl::eval::NeesSummary nees{.dimension = 3};  // x, y, yaw
};

Outcome simulateAndTrack(const drl::sim::PlanarCurve& curve, std::uint64_t seed, bool second_laser,
                         double map_resolution) {
  const drl::OccupancyGrid grid = drl::sim::makeSyntheticRoom(map_resolution);
  const drl::Pose2 placement = drl::makePose2(drl::sim::SyntheticRoom::center().x(),
                                              drl::sim::SyntheticRoom::center().y(), 0.0);
  const drl::sim::TrajectoryGenerator motion(curve, placement, drl::sim::SpeedLimits{}, 25.0);
  drl::sim::SimulationConfig sim;
  sim.seed = seed;
  if (second_laser) sim.lasers.push_back(drl::sim::rearLaser());
  const drl::Dataset data = drl::sim::simulateDataset(grid, drl::sim::motionOf(motion), sim);

  std::vector<std::string> topics{"/scan"};
  if (second_laser) topics.push_back("/scan_back");
  drl::PlanarPipelineConfig cfg;
  cfg = drl::test::withoutWallTimeLimits(cfg);  // results must not depend on load
  drl::ScanReplay replay(data, topics, cfg.assembly);
  Localizer loc = drl::makePlanarLocalizer<Localizer>(grid, cfg);
  loc.setPose(drl::toPose3(motion.startPose()), replay.scan(0).stamp);

  Outcome out;
  out.scans = replay.size();
  drl::Trajectory estimate;
  const drl::Trajectory truth = drl::eval::sortedByStamp(data.ground_truth);
  constexpr int kPlanarAxes[3] = {0, 1, 5};
  for (std::size_t k = 0; k < replay.size(); ++k) {
    const drl::ReplayInput in = replay.input(k);
    const drl::UpdateReport r = loc.update(*in.cloud, in.odometry, in.stamp);
    REQUIRE(drl::isFinite(r.pose));
    out.lost += r.status == drl::Status::Lost;
    if (r.accepted()) {
      ++out.accepted;
      estimate.push_back({in.stamp, r.pose});
      if (const auto t = drl::eval::interpolateAt(truth, in.stamp, 1.0))
        if (const auto v = drl::eval::nees(r.pose, r.covariance, *t, kPlanarAxes)) out.nees.add(*v);
    }
  }
  out.evaluation = drl::eval::evaluate(estimate, data.ground_truth, drl::eval::EvaluationOptions{});
  return out;
}

void checkAccuracy(const Outcome& o) {
  INFO("translation mean " << o.evaluation.translation.mean * 1e3 << " mm, rotation mean "
                           << drl::degrees(o.evaluation.rotation.mean) << " deg, accepted "
                           << o.accepted << "/" << o.scans);
  CHECK(o.evaluation.translation.mean <= 0.005);
  CHECK(drl::degrees(o.evaluation.rotation.mean) <= 0.2);
  CHECK(o.accepted == o.scans);
  CHECK(o.lost == 0);
  // The reported covariance is the size of the actual error: the mean NEES over the run lies
  // within its 95 % chi-square bounds (with the pipeline's default covariance.inflation, which
  // was measured on these runs; without the conversion to the base's position, or without the
  // inflation, the mean is several times the upper bound).
  INFO("NEES mean " << o.nees.mean() << " over " << o.nees.count << ", 95 % bounds ["
                    << o.nees.lowerBound() << ", " << o.nees.upperBound() << "]");
  CHECK(o.nees.count == o.accepted);
  CHECK(o.nees.mean() >= o.nees.lowerBound());
  CHECK(o.nees.mean() <= o.nees.upperBound());
}

}  // namespace

TEST_CASE("simulated circle in a 2 cm map: millimetre tracking") {
  checkAccuracy(simulateAndTrack(drl::sim::circleCurve(2.0), 1, false, 0.02));
}

TEST_CASE("simulated figure eight in a 2 cm map") {
  checkAccuracy(simulateAndTrack(drl::sim::figureEightCurve(1.5), 2, false, 0.02));
}

TEST_CASE("simulated circle in the default 5 cm map") {
  checkAccuracy(simulateAndTrack(drl::sim::circleCurve(2.0), 3, false, 0.05));
}

TEST_CASE("front and rear lasers merged into one cloud") {
  checkAccuracy(simulateAndTrack(drl::sim::circleCurve(2.0), 4, true, 0.02));
}

}  // namespace test_simulated_tracking
