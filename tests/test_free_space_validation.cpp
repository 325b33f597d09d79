// Validation that a dense or wrong map cannot fool (issue: "no confident wrong pose"): with an
// inverted map, an all-occupied map, a mirrored laser or a map of another building, every scan
// point is near *some* map point, so the inlier metrics pass; the free-space check sees the
// beams cross occupied space. The correct setup must still be accepted everywhere.
#include <catch2/catch.hpp>
#include <drl/adapters/ready_made.hpp>
#include <drl/core/point_cloud.hpp>
#include <drl/filters/grid_map_normals.hpp>
#include <drl/search/planar_map.hpp>
#include <drl/search/spatial_map.hpp>
#include <drl/search/voxel_hash.hpp>
#include <drl/validation/euclidean_validator.hpp>
#include <drl/validation/grid_map_sanity.hpp>
#include <filesystem>
#include <functional>
#include <random>
#include <string>
#include <string_view>

#include "planar_scene.hpp"
#include "test_support.hpp"

namespace test_free_space_validation {

namespace {

using GlobalLocalizer = drl::ReadyPlanarGlobalLocalizer;

drl::Pose2 truthAt(double t) {
  return drl::makePose2(3.5 + 0.4 * t, 3.0 + 0.1 * t, 0.2 + 0.05 * t);
}

drl::OccupancyGrid inverted(drl::OccupancyGrid g) {
  for (auto& c : g.cells)
    c = c == drl::OccupancyGrid::kOccupied ? drl::OccupancyGrid::kFree
                                           : drl::OccupancyGrid::kOccupied;
  return g;
}

drl::OccupancyGrid allOccupied(drl::OccupancyGrid g) {
  for (auto& c : g.cells) c = drl::OccupancyGrid::kOccupied;
  return g;
}

/// Another building: a 9 x 7 m hall with two columns and a partition, nothing like the room.
std::vector<drl::test::Segment> otherBuilding() {
  std::vector<drl::test::Segment> s;
  auto poly = [&](std::vector<Eigen::Vector2d> p, bool closed) {
    for (std::size_t i = 0; i + 1 < p.size(); ++i) s.push_back({p[i], p[i + 1]});
    if (closed) s.push_back({p.back(), p.front()});
  };
  poly({{0, 0}, {9, 0}, {9, 7}, {0, 7}}, true);
  poly({{4, 2}, {4.5, 2}, {4.5, 2.5}, {4, 2.5}}, true);
  poly({{6, 5}, {6.3, 5}, {6.3, 5.3}, {6, 5.3}}, true);
  poly({{1.5, 7}, {1.5, 4.5}}, false);
  return s;
}

drl::PointCloud cloudOf(const std::vector<Eigen::Vector3f>& points, bool mirrored) {
  drl::PointCloud c;
  for (const auto& p : points) c.points.emplace_back(p.x(), mirrored ? -p.y() : p.y(), p.z());
  return c;
}

/// Default parameters (the free-space check as shipped), without wall-time limits: results
/// must not depend on the machine's load.
drl::PlanarPipelineConfig untimedConfig() {
  drl::PlanarPipelineConfig c;
  c = drl::test::withoutWallTimeLimits(c);  // results must not depend on load
  return c;
}

/// For a world known not to have changed since it was mapped: beams may not pass mapped
/// structure at all before their end (max_free_space_crossing_ratio).
drl::PlanarPipelineConfig staticWorldConfig() {
  drl::PlanarPipelineConfig c = untimedConfig();
  for (drl::ValidationConfig* v :
       {&c.localizer.tracking_validation, &c.localizer.recovery_validation,
        &c.localizer.global_validation})
    v->max_free_space_crossing_ratio = 0.15;
  return c;
}

struct RunCounts {
  int updates = 0, accepted = 0, wrong_accepted = 0, right_accepted = 0;
  double worst_accepted_error = 0.0;
};

/// A map cache file (drl/pipeline/map_cache.hpp) per map content, in a scratch directory
/// emptied once per process: the runs below prepare the same few maps 21 times, two thirds of
/// the test's time under the sanitizers; each is now prepared once and loaded after that.
std::string mapCacheFor(const drl::OccupancyGrid& map) {
  static const std::filesystem::path dir = drl::test::scratchDir("free_space_validation_maps");
  const std::string_view cells(reinterpret_cast<const char*>(map.cells.data()),
                               map.cells.size() * sizeof(map.cells[0]));
  return (dir / (std::to_string(std::hash<std::string_view>{}(cells)) + ".drlcache")).string();
}

/// 24 updates along the path, the scans from the real room; `start` is the pose the user
/// gives (none: the global stage must find it).
RunCounts run(const drl::OccupancyGrid& map, bool mirrored, const std::optional<drl::Pose2>& start,
              drl::PlanarPipelineConfig config = untimedConfig()) {
  const auto room = drl::test::roomSegments();
  config.map.cache = mapCacheFor(map);
  GlobalLocalizer loc(map, config);
  if (start) loc.setPose(drl::toPose3(*start), 0.0);
  const drl::Pose3 odom0_inv = drl::toPose3(truthAt(0.0)).inverse();
  RunCounts n;
  for (int k = 0; k < 24; ++k) {
    const double t = 0.125 * k;
    const auto cloud = cloudOf(drl::test::scanFrom(room, truthAt(t), 720, 0.005, k + 1), mirrored);
    const auto r = loc.update(cloud, odom0_inv * drl::toPose3(truthAt(t)), t);
    ++n.updates;
    if (!r.accepted()) continue;
    ++n.accepted;
    const drl::Pose2 p = drl::toPose2(r.pose), truth = truthAt(t);
    const double dt = (p.translation() - truth.translation()).norm();
    const double dr = std::abs(drl::normalizeAngle(drl::yawOf(p) - drl::yawOf(truth)));
    n.worst_accepted_error = std::max(n.worst_accepted_error, dt);
    if (dt > 0.3 || dr > drl::radians(10.0)) {
      ++n.wrong_accepted;
      UNSCOPED_INFO("update " << k << ": " << drl::toString(r.status) << " " << dt << " m off, "
                              << drl::degrees(dr) << " deg; free-space violations "
                              << r.validation.free_space_violations << "/"
                              << r.validation.free_space_beams << ", inlier ratio "
                              << r.validation.inlier_ratio);
    } else if (dt < 0.05) {
      ++n.right_accepted;
    }
  }
  return n;
}

}  // namespace

TEST_CASE("free-space check: a dense map passes the inlier metrics, its beams cross the map") {
  const auto segs = drl::test::roomSegments();
  const drl::OccupancyGrid grid = drl::test::rasterize(segs, 0.02);
  const drl::Pose2 truth = drl::makePose2(4.0, 2.5, 0.4);
  std::vector<Eigen::Vector2f> source;
  for (const auto& p : drl::test::scanFrom(segs, truth, 720, 0.005)) source.push_back(p.head<2>());
  drl::RegistrationResult reg;
  reg.termination = drl::Termination::Converged;
  reg.pose = drl::toPose3(truth);
  drl::EuclideanValidator validator;
  validator.setSensorOrigin(Eigen::Vector3d(0.2, 0.0, 0.5));  // a laser ahead of the base
  const drl::ValidationConfig c{.max_free_space_violation_ratio = 0.1};
  auto validate = [&](const drl::OccupancyGrid& g) {
    const auto map = drl::PlanarMap<>::fromCloud(drl::planarMapFromGrid(g), 1.0f);
    return validator.validate(c, reg, map, source, reg.pose, std::nullopt);
  };

  const drl::Validation right = validate(grid);
  CHECK(right.accepted);
  CHECK(right.free_space_beams >= 60);
  CHECK(right.free_space_violation_ratio < 0.02);

  for (const auto& [name, g] :
       {std::pair{"inverted", inverted(grid)}, std::pair{"all occupied", allOccupied(grid)}}) {
    INFO(name << " map");
    const drl::Validation v = validate(g);
    CHECK(v.inlier_ratio > 0.99);  // what used to make such a pose "tracking"
    CHECK(v.free_space_violation_ratio > 0.9);
    CHECK((v.reasons & drl::kRejectFreeSpace));
    CHECK_FALSE(v.accepted);
  }

  // The same pose 0.4 m off against the right map: some beams now end behind walls.
  reg.pose = drl::toPose3(drl::makePose2(4.4, 2.5, 0.4));
  const drl::Validation off = validate(grid);
  CHECK(off.free_space_violation_ratio > 0.1);

  // Off by default in a bare ValidationConfig: nothing is walked.
  const auto map = drl::PlanarMap<>::fromCloud(drl::planarMapFromGrid(grid), 1.0f);
  CHECK(validator.validate({}, reg, map, source, reg.pose, std::nullopt).free_space_beams == 0);
}

TEST_CASE("no confident wrong pose: inverted, all-occupied and foreign maps, a mirrored laser") {
  const drl::OccupancyGrid room = drl::test::rasterize(drl::test::roomSegments(), 0.02);
  const drl::OccupancyGrid other = drl::test::rasterize(otherBuilding(), 0.02, 9.5, 7.5);

  // The correct setup, from the global stage and from a given pose, is accepted throughout,
  // with the defaults and with the static-world check.
  for (const bool strict : {false, true}) {
    for (const bool given : {false, true}) {
      INFO("correct setup, initial pose " << (given ? "given" : "from the global stage")
                                          << (strict ? ", static world" : ""));
      const RunCounts n = run(room, false, given ? std::optional(truthAt(0.0)) : std::nullopt,
                              strict ? staticWorldConfig() : untimedConfig());
      CHECK(n.wrong_accepted == 0);
      CHECK(n.right_accepted >= n.updates - 1);
    }
  }

  struct Setup {
    const char* name;
    drl::OccupancyGrid map;
    bool mirrored;
  };
  // With the defaults. A mirrored laser inside this closed room is not among them: its beams
  // all end on the room's walls, so only the static-world check below sees it.
  const Setup setups[] = {{"inverted map", inverted(room), false},
                          {"all-occupied map", allOccupied(room), false},
                          {"map of another building", other, false}};
  // Initial poses: none (the global stage), the right one, and one a user got 0.5 m wrong
  // (against a dense map, tracking then "holds" it: every point has a map point nearby).
  const drl::Pose2 wrong_start =
      drl::makePose2(truthAt(0.0).translation().x() + 0.4, truthAt(0.0).translation().y() - 0.3,
                     drl::yawOf(truthAt(0.0)));
  const std::optional<drl::Pose2> starts[] = {std::nullopt, truthAt(0.0), wrong_start};
  const char* start_names[] = {"from the global stage", "given", "given 0.5 m wrong"};
  // The inverted and the all-occupied map are refused when the localizer is made (the map
  // check, drl/validation/grid_map_sanity.hpp); with that check off, the run-time validation
  // must still reject every wrong pose.
  drl::PlanarPipelineConfig unchecked = untimedConfig();
  unchecked.map.max_occupied_fraction = 1.0;
  for (const Setup& s : setups) {
    INFO(s.name);
    const bool dense = std::string(s.name) != "map of another building";
    if (dense) {
      CHECK_THROWS_WITH(GlobalLocalizer(s.map, untimedConfig()),
                        Catch::Contains("map.max_occupied_fraction"));
    } else {
      CHECK_NOTHROW(GlobalLocalizer(s.map, untimedConfig()));
    }
    for (int i = 0; i < 3; ++i) {
      INFO("initial pose " << start_names[i]);
      const RunCounts n = run(s.map, s.mirrored, starts[i], unchecked);
      CHECK(n.wrong_accepted == 0);
    }
  }
  // A global search given too few orientations (60 degree steps: six headings), the right
  // map, no initial pose: its hypotheses are far from the truth; none may be accepted wrong.
  {
    drl::PlanarPipelineConfig coarse = untimedConfig();
    coarse.global.branch_and_bound.angular_step = drl::radians(60.0);
    INFO("global search with 60 degree orientation steps");
    CHECK(run(room, false, std::nullopt, coarse).wrong_accepted == 0);
  }
  for (int i = 0; i < 3; ++i) {
    INFO("mirrored laser, static world, initial pose " << start_names[i]);
    CHECK(run(room, true, starts[i], staticWorldConfig()).wrong_accepted == 0);
  }
  // A mirrored laser with the defaults: the mirrored scan registered as a rival
  // (LocalizerConfig::min_ratio_over_mirrored) refuses every global and recovery result the
  // mirrored scan explains as well or better. Without it, recovery from the given pose turns
  // the mirrored scan 23 degrees onto the closed room's walls and tracking follows it.
  for (int i = 0; i < 3; ++i) {
    INFO("mirrored laser, defaults, initial pose " << start_names[i]);
    CHECK(run(room, true, starts[i]).wrong_accepted == 0);
  }
  drl::PlanarPipelineConfig no_mirror_check = untimedConfig();
  no_mirror_check.localizer.min_ratio_over_mirrored = 0.0;
  INFO("mirrored laser, given pose, no mirrored-scan check");
  CHECK(run(room, true, starts[1], no_mirror_check).wrong_accepted > 0);
}

TEST_CASE("grid maps localization cannot trust are refused at load time") {
  using Catch::Contains;
  const drl::OccupancyGrid room = drl::test::rasterize(drl::test::roomSegments(), 0.02);
  const drl::GridMapCensus census = drl::censusOf(room);
  INFO("room: " << census.occupied << " occupied, " << census.free << " free, " << census.other
                << " other cells");
  REQUIRE(census.free > census.occupied);
  CHECK_NOTHROW(drl::requireSaneGridMap(room, 0.5));
  // Inverted: the walls free, the rest occupied.
  CHECK_THROWS_WITH(
      drl::requireSaneGridMap(inverted(room), 0.5),
      Contains("known cells") && Contains("are occupied, more than") && Contains("negate"));
  CHECK_THROWS_WITH(
      drl::requireSaneGridMap(allOccupied(room), 0.5),
      Contains("every one of its " + std::to_string(room.cells.size()) + " cells is occupied"));
  // The threshold is the fraction of the known cells: just above and just below the room's own.
  const double fraction =
      static_cast<double>(census.occupied) / static_cast<double>(census.occupied + census.free);
  CHECK_NOTHROW(drl::requireSaneGridMap(room, fraction * 1.01));
  CHECK_THROWS(drl::requireSaneGridMap(room, fraction * 0.99));
  // 1 is off, even for an all-occupied map.
  CHECK_NOTHROW(drl::requireSaneGridMap(allOccupied(room), 1.0));
  // Walls and unknown space only (a plan, or the first scan of a SLAM run): nothing to judge.
  drl::OccupancyGrid walls = room;
  for (auto& c : walls.cells)
    if (c == drl::OccupancyGrid::kFree) c = drl::OccupancyGrid::kUnknown;
  CHECK_NOTHROW(drl::requireSaneGridMap(walls, 0.5));
  // The parameter file's key, checked for its range.
  drl::PlanarPipelineConfig c;
  c.map.max_occupied_fraction = 0.5;
  CHECK_THROWS_WITH(GlobalLocalizer(inverted(room), c),
                    Contains("map.max_occupied_fraction = 0.5:"));
}

TEST_CASE("free-space check in 6 DoF: a filled voxel map and a shifted pose are seen") {
  // A closed 4 x 3 x 2.5 m room of surface points (2.5 cm apart, normals inwards); the sensor
  // at (1.5, 1.2, 1.0) sees every wall, so the correct pose has no beam through the map.
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u01(0.0f, 1.0f);
  const Eigen::Vector3f size(4.0f, 3.0f, 2.5f), sensor(1.5f, 1.2f, 1.0f);
  drl::SpatialMap<drl::VoxelHash3> room;
  for (int axis = 0; axis < 3; ++axis) {
    for (const float side : {0.0f, 1.0f}) {
      const int a = (axis + 1) % 3, b = (axis + 2) % 3;
      for (float x = 0.0f; x < size[a]; x += 0.025f) {
        for (float y = 0.0f; y < size[b]; y += 0.025f) {
          Eigen::Vector3f p, n = Eigen::Vector3f::Zero();
          p[axis] = side * size[axis];
          p[a] = x;
          p[b] = y;
          n[axis] = side > 0.0f ? -1.0f : 1.0f;
          room.points.push_back(p);
          room.normals.push_back(n);
        }
      }
    }
  }
  room.search.resolution = 0.05f;
  room.build(0.5f);
  // Beams: 400 random room points, in the sensor frame (identity rotation).
  std::vector<Eigen::Vector3f> beams;
  for (int i = 0; i < 400; ++i) {
    const auto k = static_cast<std::size_t>(u01(rng) * static_cast<float>(room.points.size() - 1));
    beams.push_back(room.points[k] - sensor);
  }
  drl::RegistrationResult reg;
  reg.termination = drl::Termination::Converged;
  reg.pose = drl::makePose3(sensor.x(), sensor.y(), sensor.z(), 0.0, 0.0, 0.0);
  drl::EuclideanValidator validator;  // sensor origin: the pose itself (a camera's base)
  const drl::ValidationConfig c{.inlier_distance = 0.04f, .max_free_space_violation_ratio = 0.1};

  const drl::Validation right = validator.validate(c, reg, room, beams, reg.pose, std::nullopt);
  CHECK(right.accepted);
  CHECK(right.free_space_beams >= 50);  // at most 64, strided over the 400
  CHECK(right.free_space_violation_ratio < 0.02);

  // Shifted 0.5 m along x: the beams towards the far wall now end beyond it.
  drl::RegistrationResult shifted = reg;
  shifted.pose.translation().x() += 0.5;
  const drl::Validation off = validator.validate(c, shifted, room, beams, reg.pose, std::nullopt);
  CHECK(off.free_space_violation_ratio > 0.1);
  CHECK((off.reasons & drl::kRejectFreeSpace));

  // The room filled with points (an "all occupied" voxel map): every beam crosses it.
  drl::SpatialMap<drl::VoxelHash3> filled;
  // (a 1 m cube of it around the sensor keeps the test small; 2 cm voxels are fine enough to
  // tell that the sensor is on a map point)
  for (int i = 20; i <= 40; ++i)
    for (int j = 14; j <= 34; ++j)
      for (int k = 10; k <= 30; ++k) filled.points.emplace_back(0.05f * i, 0.05f * j, 0.05f * k);
  filled.search.resolution = 0.02f;
  filled.build(0.1f);
  const drl::Validation dense = validator.validate(c, reg, filled, beams, reg.pose, std::nullopt);
  CHECK(dense.free_space_violation_ratio > 0.9);
  CHECK((dense.reasons & drl::kRejectFreeSpace));
}

}  // namespace test_free_space_validation
