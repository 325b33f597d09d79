// The ready-made localizers behind their compile firewall (drl/adapters/ready_made.hpp): built
// from a map_server map file with the map cache next to it, from a grid, and in 6 DoF from a
// map cloud; a bad map file is refused naming it. (The global stage through the same facade is
// exercised by test_free_space_validation's no-confident-wrong-pose case.)
#include <catch2/catch.hpp>
#include <cmath>
#include <drl/adapters/ready_made.hpp>
#include <drl/io/map_server_writer.hpp>
#include <drl/pipeline/map_cache.hpp>
#include <filesystem>
#include <string>

#include "planar_scene.hpp"
#include "test_support.hpp"

namespace test_ready_made {

namespace {

drl::PointCloud cloudOf(const std::vector<Eigen::Vector3f>& points) {
  drl::PointCloud c;
  c.points = points;
  return c;
}

/// Six updates along a short arc from the true start pose; the largest position error of the
/// accepted poses, and how many were accepted.
template <class L>
std::pair<int, double> trackArc(L& localizer, const std::vector<drl::test::Segment>& room) {
  localizer.setPose(drl::toPose3(drl::test::arcPose(0.0)), 0.0);
  const drl::Pose3 odom0_inv = drl::toPose3(drl::test::arcPose(0.0)).inverse();
  int accepted = 0;
  double worst = 0.0;
  for (int k = 0; k < 6; ++k) {
    const double t = 0.25 * k;
    const drl::Pose2 truth = drl::test::arcPose(t);
    const auto r = localizer.update(cloudOf(drl::test::scanFrom(room, truth, 720, 0.005, k + 1)),
                                    odom0_inv * drl::toPose3(truth), t);
    if (!r.accepted()) continue;
    ++accepted;
    worst = std::max(worst, (drl::toPose2(r.pose).translation() - truth.translation()).norm());
  }
  return {accepted, worst};
}

}  // namespace

TEST_CASE("ready-made 3 DoF localizer from a map file: tracks, caches the map next to it") {
  const auto room = drl::test::roomSegments();
  const auto dir = drl::test::scratchDir("ready_made");
  const std::string yaml = (dir / "room.yaml").string();
  drl::writeOccupancyGrid(drl::test::rasterize(room, 0.02), yaml);
  drl::PlanarPipelineConfig config;
  config = drl::test::withoutWallTimeLimits(config);  // results must not depend on load

  drl::MapCacheReport first, second;
  auto localizer = drl::loadReadyLocalizer<drl::ReadyPlanarGlobalLocalizer>(yaml, config, &first);
  CHECK(first.status == drl::MapCacheStatus::Created);
  CHECK(first.path == yaml + ".drlcache");
  CHECK(std::filesystem::exists(yaml + ".drlcache"));
  const auto [accepted, worst] = trackArc(localizer, room);
  CHECK(accepted == 6);
  CHECK(worst < 0.02);
  REQUIRE(localizer.pose());
  CHECK_FALSE(localizer.lost());
  localizer.clearPose();
  CHECK_FALSE(localizer.pose());

  // The second start loads the prepared map and tracks the same.
  auto again = drl::loadReadyLocalizer<drl::ReadyPlanarLocalizer>(yaml, config, &second);
  CHECK(second.status == drl::MapCacheStatus::Loaded);
  const auto [accepted_again, worst_again] = trackArc(again, room);
  CHECK(accepted_again == 6);
  CHECK(worst_again < 0.02);

  // From a grid in memory nothing is cached ("" is resolved only against a map file). A 3 DoF
  // sensor pose moves only the origin of the free-space check's beams (the scans are in the
  // base frame): 20 cm ahead of the base, tracking is unchanged.
  drl::MapCacheReport in_memory;
  drl::ReadyPlanarLocalizer from_grid(drl::test::rasterize(room, 0.02), config, &in_memory);
  CHECK(in_memory.status == drl::MapCacheStatus::MemoryOnly);
  from_grid.setSensorPose(drl::makePose3(0.2, 0.0, 0.3, 0.0, 0.0, 0.0));
  CHECK(trackArc(from_grid, room).first == 6);

  CHECK_THROWS_WITH(
      drl::loadReadyLocalizer<drl::ReadyPlanarLocalizer>((dir / "missing.yaml").string(), config),
      Catch::Contains("missing.yaml"));
  // They have no map updater: a map update in the parameters is refused, not ignored.
  drl::PlanarPipelineConfig updating = config;
  updating.map_update.mode = drl::MapUpdateMode::Occupancy;
  CHECK_THROWS_WITH(drl::ReadyPlanarLocalizer(drl::test::rasterize(room, 0.02), updating),
                    Catch::Contains("map_update.mode occupancy"));
}

TEST_CASE("ready-made 6 DoF localizer from a map cloud corrects a 4 cm offset") {
  // A closed 3 x 2 x 2 m box of surface points 5 cm apart; the sensor at (1.2, 0.8, 0.9) sees
  // every wall. The cloud is the box in the sensor frame, the given pose 4 cm off.
  const Eigen::Vector3f size(3.0f, 2.0f, 2.0f), sensor(1.2f, 0.8f, 0.9f);
  drl::PointCloud box, seen;
  for (int axis = 0; axis < 3; ++axis) {
    for (const float side : {0.0f, 1.0f}) {
      const int a = (axis + 1) % 3, b = (axis + 2) % 3;
      for (float x = 0.0f; x < size[a]; x += 0.05f) {
        for (float y = 0.0f; y < size[b]; y += 0.05f) {
          Eigen::Vector3f p;
          p[axis] = side * size[axis];
          p[a] = x;
          p[b] = y;
          box.points.push_back(p);
          seen.points.push_back(p - sensor);
        }
      }
    }
  }
  drl::SpatialPipelineConfig config;
  config.map.search_resolution = 0.04f;  // a coarser nearest-point hash: less to precompute
  config = drl::test::withoutWallTimeLimits(config);  // results must not depend on load
  drl::ReadySpatialLocalizer localizer(box, config);
  localizer.setSensorPose(drl::Pose3::Identity());
  const drl::Pose3 truth = drl::makePose3(sensor.x(), sensor.y(), sensor.z(), 0.0, 0.0, 0.0);
  localizer.setPose(
      drl::makePose3(sensor.x() + 0.03, sensor.y() - 0.02, sensor.z() + 0.01, 0.0, 0.0, 0.01), 0.0);
  const auto r = localizer.update(seen, drl::Pose3::Identity(), 0.1);
  INFO(drl::toString(r.status));
  REQUIRE(r.accepted());
  CHECK((r.pose.translation() - truth.translation()).norm() < 0.005);
  CHECK(Eigen::AngleAxisd(r.pose.linear().transpose() * truth.linear()).angle() < 0.002);
}

}  // namespace test_ready_made
