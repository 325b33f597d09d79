// The synthetic warehouse (tools/include/drl/sim/synthetic_warehouse.hpp), and global
// localization in it: places a scan can tell apart are found, shelf-row twins are reported as
// ambiguous, and no wrong pose is ever accepted. The scale figures (20 - 200 m halls) are
// benchmarks (benchmarks/bench_warehouse.cpp), not tests.

#include <catch2/catch.hpp>
#include <drl/global/branch_and_bound_2d.hpp>
#include <drl/pipeline/planar_localizer.hpp>
#include <drl/pipeline/planar_pipeline_config.hpp>
#include <drl/sim/synthetic_warehouse.hpp>
#include <random>
#include <vector>

#include "test_support.hpp"

namespace test_warehouse {

using drl::sim::WarehouseLayout;

/// 30 x 24 m: one block of four rack rows (three aisles that are twins of each other), small
/// enough for the sanitizer build.
WarehouseLayout smallHall() {
  WarehouseLayout w;
  w.width = 30.0;
  w.depth = 24.0;
  return w;
}

TEST_CASE("synthetic warehouse: racks, aisles and landmarks where the plan puts them") {
  const WarehouseLayout layout = smallHall();
  const drl::sim::WarehousePlan plan = drl::sim::planWarehouse(layout);
  const drl::OccupancyGrid g = drl::sim::makeSyntheticWarehouse(layout);
  REQUIRE(plan.blocks == 1);
  REQUIRE(plan.racks.size() == 4);
  REQUIRE(plan.aisle_centres_y.size() == 3);
  const double r = layout.resolution;
  for (const auto& rack : plan.racks) {
    const double cx = 0.5 * (rack.x0 + rack.x1), cy = 0.5 * (rack.y0 + rack.y1);
    CHECK(g.valueAt({cx, cy}) == drl::OccupancyGrid::kUnknown);  // inside: never seen
    CHECK(g.valueAt({cx, rack.y0 + 0.5 * r}) == drl::OccupancyGrid::kOccupied);  // its faces
    CHECK(g.valueAt({cx, rack.y1 - 0.5 * r}) == drl::OccupancyGrid::kOccupied);
    CHECK(g.valueAt({rack.x0 + 0.5 * r, cy}) == drl::OccupancyGrid::kOccupied);
    CHECK(g.valueAt({cx, rack.y0 - 0.5}) == drl::OccupancyGrid::kFree);  // floor in front
  }
  for (double y : plan.aisle_centres_y) {
    for (double x = plan.racks.front().x0; x <= plan.racks.front().x1; x += 1.0)
      CHECK(drl::sim::isClearFloor(g, {x, y}, 1.0));
  }
  CHECK(g.valueAt({-0.5 * r, 5.0}) == drl::OccupancyGrid::kOccupied);  // the left wall's face
  CHECK(g.valueAt({-layout.wall_thickness + r, 5.0}) == drl::OccupancyGrid::kUnknown);
  // Outlines only: the occupied cells follow the faces' length, not the hall's area.
  CHECK(g.occupiedCount() < g.cells.size() / 20);

  // In the middle aisle, away from the cross aisles, the scan is seen again one aisle up or
  // down; in front of the office it is not.
  const drl::sim::LaserModel laser = drl::sim::warehouseLaser();
  const drl::sim::RayCaster caster(g);
  const drl::Pose2 mid_aisle = drl::makePose2(15.0, plan.aisle_centres_y[1], drl::radians(20.0));
  std::mt19937_64 noise(5);
  const auto scanAt = [&](const drl::Pose2& p) {
    return drl::sim::stationaryScanCloud(caster, p, laser, noise);
  };
  const drl::PointCloud aisle_scan = scanAt(mid_aisle);
  CHECK(drl::sim::offMapShare(g, aisle_scan, mid_aisle) < 0.01);  // it fits where it was taken
  CHECK(drl::sim::twinFitDifference(g, plan, aisle_scan, mid_aisle) < 0.05);
  const drl::Pose2 office = drl::makePose2(layout.width - 6.0, 3.0, drl::radians(-60.0));
  const drl::PointCloud office_scan = scanAt(office);
  CHECK(drl::sim::offMapShare(g, office_scan, office) < 0.01);
  CHECK(drl::sim::twinFitDifference(g, plan, office_scan, office) > 0.2);

  CHECK_THROWS_WITH(drl::sim::planWarehouse(WarehouseLayout::ofWidth(5.0)),
                    Catch::Contains("width must be within"));
}

TEST_CASE("warehouse, single scans without a prior: twins are ambiguous, no wrong pose") {
  using Localizer =
      drl::PlanarLocalizer<drl::PointToLine, drl::PointToPoint, drl::BranchAndBound2D>;
  const WarehouseLayout layout = smallHall();
  const drl::sim::WarehousePlan plan = drl::sim::planWarehouse(layout);
  const drl::OccupancyGrid g = drl::sim::makeSyntheticWarehouse(layout);
  drl::PlanarPipelineConfig cfg;
  cfg = drl::test::withoutWallTimeLimits(cfg);  // results must not depend on load
  Localizer loc = drl::makePlanarLocalizer<Localizer>(g, cfg);
  const drl::sim::LaserModel laser = drl::sim::warehouseLaser();
  const drl::sim::RayCaster caster(g);
  std::mt19937_64 noise(7);
  int twins = 0, twins_accepted = 0, distinct = 0, distinct_found = 0, wrong = 0;
  double stamp = 0.0;
  // Places in the racked part of the hall and in front of it.
  for (const drl::Pose2& truth :
       drl::sim::randomClearPoses(g, 0.0, 0.0, layout.width, layout.depth, 12, 3)) {
    const drl::PointCloud scan = drl::sim::stationaryScanCloud(caster, truth, laser, noise);
    loc.clearPose();
    const drl::UpdateReport r = loc.update(scan, drl::Pose3::Identity(), stamp += 1.0);
    const drl::Pose2 pose = drl::toPose2(r.pose);
    const double error = (pose.translation() - truth.translation()).norm();
    const double yaw_error = std::abs(drl::normalizeAngle(drl::yawOf(pose) - drl::yawOf(truth)));
    // How much better the scan fits the truth than its twins and than every distinct rival the
    // search reported (the share of its points that miss the map there).
    double difference = drl::sim::twinFitDifference(g, plan, scan, truth);
    for (std::uint32_t h = 0; h < r.global.reported; ++h) {
      const drl::Pose2 rival = drl::toPose2(r.global.hypotheses[h].pose);
      if ((rival.translation() - truth.translation()).norm() < 0.5) continue;
      difference = std::min(difference, drl::sim::offMapShare(g, scan, rival));
    }
    INFO("place (" << truth.translation().transpose() << ", "
                   << drl::yawOf(truth) * 180.0 / std::numbers::pi << " deg): twin difference "
                   << difference << ", accepted " << r.accepted() << ", ambiguous " << r.ambiguous()
                   << ", error " << error << " m");
    if (r.accepted() && (error > 0.3 || yaw_error > drl::radians(10.0))) ++wrong;
    if (difference < 0.05) {
      ++twins;
      twins_accepted += r.accepted() ? 1 : 0;
      CHECK(!r.accepted());
    } else if (difference >= 0.2) {
      ++distinct;
      distinct_found += r.accepted() && error <= 0.1 && yaw_error <= drl::radians(3.0) ? 1 : 0;
    }
  }
  WARN("warehouse 30 x 24 m, 12 places: "
       << distinct_found << " / " << distinct << " distinct places found, " << twins_accepted
       << " / " << twins << " twins accepted, " << wrong << " wrong poses accepted");
  CHECK(wrong == 0);
  // The sample must hold both kinds, or the test says nothing about one of them.
  REQUIRE(twins >= 2);
  REQUIRE(distinct >= 2);
  CHECK(distinct_found == distinct);
}

}  // namespace test_warehouse
