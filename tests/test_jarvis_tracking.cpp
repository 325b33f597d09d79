// The paper's test 1.06-1.10 on the real Jarvis recording, end to end: bag -> dataset ->
// de-skewed scans -> 3 DoF pipeline -> evaluation against the NAV350 ground truth with the
// dataset README's protocol (correction T_corr, 0.135 s lag, xy distance and yaw errors).
#include <catch2/catch.hpp>
#include <cstdlib>
#include <drl/adapters/yaml_occupancy_grid.hpp>
#include <drl/eval/trajectory_evaluation.hpp>
#include <drl/pipeline/planar_localizer.hpp>
#include <drl/replay/dataset.hpp>
#include <drl/replay/scan_replay.hpp>
#include <drl/search/kdtree.hpp>
#include <optional>

#include "jarvis_recording.hpp"
#include "test_support.hpp"

namespace test_jarvis_tracking {

namespace {

struct RunResult {
  drl::Trajectory estimate;
  std::size_t scans = 0;
  int lost = 0;
};

template <class L>
RunResult run(const drl::Dataset& data, const drl::OccupancyGrid& grid,
              const drl::PlanarPipelineConfig& cfg) {
  drl::ScanReplay replay(data, {"/driver_laser_navigation/laser_scan"}, cfg.assembly);
  L loc = drl::makePlanarLocalizer<L>(grid, cfg);
  loc.setPose(drl::toPose3(drl::makePose2(14.937, 6.079, 3.110)), replay.scan(0).stamp);
  RunResult out;
  out.scans = replay.size();
  for (std::size_t k = 0; k < replay.size(); ++k) {
    const std::optional<drl::ReplayInput> in = replay.inputIfCovered(k);
    if (!in) continue;  // the last scan ends after the last odometry sample
    const drl::UpdateReport r = loc.update(*in->cloud, in->odometry, in->stamp);
    REQUIRE(drl::isFinite(r.pose));
    out.lost += r.status == drl::Status::Lost;
    if (r.accepted()) out.estimate.push_back({in->stamp, r.pose});
  }
  return out;
}

drl::eval::EvaluationResult score(const RunResult& run, const drl::Dataset& data) {
  drl::eval::EvaluationOptions opt;
  opt.gt_correction = drl::test::jarvisGroundTruthCorrection();
  opt.gt_time_offset = -0.135;
  opt.mode = drl::eval::ErrorMode::Planar3Dof;
  return drl::eval::evaluate(run.estimate, data.ground_truth, opt);
}

}  // namespace

TEST_CASE("Jarvis circular path fast: accuracy against ground truth (paper tests 1.06-1.10)") {
  const auto jarvis = drl::test::loadJarvisCircularPathFast("jarvis_tracking");
  if (!jarvis) return;
  const auto& [data, grid] = *jarvis;
  drl::PlanarPipelineConfig cfg;
  cfg = drl::test::withoutWallTimeLimits(cfg);  // results must not depend on load

  const RunResult r =
      run<drl::PlanarLocalizer<drl::PointToLine, drl::PointToPoint>>(data, grid, cfg);
  const auto e = score(r, data);
  INFO("translation mean " << e.translation.mean * 1e3 << " mm, rotation mean "
                           << drl::degrees(e.rotation.mean) << " deg, poses " << r.estimate.size()
                           << "/" << r.scans);
  CHECK(e.translation.mean <= 0.011);
  CHECK(drl::degrees(e.rotation.mean) <= 0.50);
  CHECK(static_cast<double>(r.estimate.size()) >= 0.99 * static_cast<double>(r.scans));
  CHECK(r.lost == 0);
  CHECK(e.scored >= 195);

  SECTION("without de-skew the error is several times larger") {
    drl::PlanarPipelineConfig naive = cfg;
    naive.assembly.deskew = false;
    const auto en = score(
        run<drl::PlanarLocalizer<drl::PointToLine, drl::PointToPoint>>(data, grid, naive), data);
    CHECK(en.translation.mean > 2.0 * e.translation.mean);
  }
  SECTION("point-to-point tracking through the kd-tree also tracks the whole run") {
    drl::PlanarPipelineConfig p2p = cfg;
    p2p.tracking.objective = drl::PlanarObjective::PointToPoint;
    const RunResult rp =
        run<drl::PlanarLocalizer<drl::PointToPoint, drl::PointToPoint, drl::NoStage, drl::KdTree2>>(
            data, grid, p2p);
    const auto ep = score(rp, data);
    INFO("p2p kd-tree translation mean " << ep.translation.mean * 1e3 << " mm");
    CHECK(ep.translation.mean <= 0.015);
    CHECK(rp.lost == 0);
  }
}

}  // namespace test_jarvis_tracking
