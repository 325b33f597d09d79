// SLAM (paper section 2.6, DRL's SLAM mode): tracking from an empty map. The first scan
// becomes the map (drl/mapping/slam_seed_grid.hpp), each accepted scan after it is integrated
// by the occupancy updater, which extends the grid as the robot explores. Scored against the
// exact ground truth of a simulated room: the trajectory, and the built map against the true
// walls.

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <drl/adapters/yaml_occupancy_grid.hpp>
#include <drl/eval/trajectory_evaluation.hpp>
#include <drl/mapping/occupancy_grid_updater.hpp>
#include <drl/mapping/slam_seed_grid.hpp>
#include <drl/pipeline/planar_localizer.hpp>
#include <drl/replay/dataset.hpp>
#include <drl/replay/tum_trajectory.hpp>
#include <drl/sim/dataset_simulator.hpp>
#include <drl/sim/synthetic_map.hpp>
#include <drl/sim/trajectory_generator.hpp>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "circling_room_program.hpp"
#include "planar_scene.hpp"
#include "pose_error_tally.hpp"
#include "test_support.hpp"

namespace test_slam {

namespace {

using Slam = drl::Override<drl::PlanarPolicies<>, drl::WithMapUpdater<drl::OccupancyGridUpdater>>;

double distanceToSegment(const Eigen::Vector2d& p, const drl::test::Segment& s) {
  const Eigen::Vector2d d = s.b - s.a;
  const double t = std::clamp((p - s.a).dot(d) / d.squaredNorm(), 0.0, 1.0);
  return (s.a + t * d - p).norm();
}

double distanceToWalls(const Eigen::Vector2d& p, const std::vector<drl::test::Segment>& walls) {
  double best = INFINITY;
  for (const auto& s : walls) best = std::min(best, distanceToSegment(p, s));
  return best;
}

struct SlamRun : drl::test::PoseErrorTally {
  double map_mean = 0.0, map_p95 = 0.0;  // m, occupied cells' centres to the true walls
  std::size_t occupied = 0;
  int grid_width = 0, grid_height = 0, seed_width = 0, seed_height = 0;
};

/// A scan of a laser that sees up to max_range.
std::vector<Eigen::Vector3f> laserScan(const std::vector<drl::test::Segment>& walls,
                                       const drl::Pose2& pose, unsigned seed, double max_range) {
  std::vector<Eigen::Vector3f> scan = drl::test::scanFrom(walls, pose, 720, 0.01, seed);
  std::erase_if(scan, [&](const Eigen::Vector3f& p) { return p.norm() > max_range; });
  return scan;
}

/// Drives `truth` through the walls from an empty map: the first scan seeds it.
template <class Truth>
SlamRun slam(const std::vector<drl::test::Segment>& walls, Truth truth, int scans, double max_range,
             double resolution) {
  auto cfg = drl::test::withoutWallTimeLimits(drl::PlanarPipelineConfig{});
  cfg.map_update.mode = drl::MapUpdateMode::Occupancy;
  cfg.map_update.occupancy.grow = true;
  const drl::Pose2 start = truth(0.0);
  const auto first = laserScan(walls, start, 100, max_range);
  const drl::OccupancyGrid seed = drl::slamSeedGrid(first, start, resolution);
  auto loc = drl::makePlanarLocalizer<drl::Localizer<Slam>>(seed, cfg);
  loc.setPose(drl::toPose3(start), 0.0);
  std::mt19937 rng(4);
  std::normal_distribution<double> odo_noise(0.0, 0.005);
  drl::Pose2 odometry = start;
  SlamRun r;
  r.seed_width = seed.width;
  r.seed_height = seed.height;
  for (int k = 0; k < scans; ++k) {
    const double t = 0.1 * k;
    const drl::Pose2 gt = truth(t);
    if (k > 0) {  // odometry: the true step with 5 mm / 1 mrad noise per step
      const drl::Pose2 step = truth(t - 0.1).inverse(Eigen::Isometry) * gt;
      odometry =
          odometry * step * drl::makePose2(odo_noise(rng), odo_noise(rng), 0.2 * odo_noise(rng));
    }
    const auto scan = k == 0 ? first : laserScan(walls, gt, 100 + k, max_range);
    r.add(loc.update(scan, drl::toPose3(odometry), t), gt.translation());
  }
  const drl::OccupancyGrid& g = loc.map_updater.grid();
  r.grid_width = g.width;
  r.grid_height = g.height;
  std::vector<double> d;
  for (int j = 0; j < g.height; ++j)
    for (int i = 0; i < g.width; ++i)
      if (g.at(i, j) == drl::OccupancyGrid::kOccupied)
        d.push_back(distanceToWalls(g.cellCenter(i, j), walls));
  r.occupied = d.size();
  if (!d.empty()) {
    double s = 0.0;
    for (double v : d) s += v;
    r.map_mean = s / static_cast<double>(d.size());
    std::sort(d.begin(), d.end());
    r.map_p95 = d[d.size() * 95 / 100];
  }
  return r;
}

}  // namespace

TEST_CASE("SLAM, 3 DoF: from an empty map in a simulated room, the map is built as it goes") {
  // An ellipse around the room's middle (most of a lap at 10 Hz), 1 cm range noise, noisy
  // odometry: the first scan sees most of the room, later ones the parts it hid.
  const auto walls = drl::test::roomSegments();
  auto truth = [](double t) {
    const double a = 0.25 * t;
    return drl::makePose2(5.0 + 2.5 * std::cos(a), 2.7 + 1.2 * std::sin(a), a + M_PI / 2);
  };
  const SlamRun r = slam(walls, truth, 250, 30.0, 0.01);
  WARN("SLAM in the simulated room: "
       << r.accepted << "/" << r.scans << " accepted, trajectory "
       << "error mean " << r.meanError() * 1e3 << " mm, max " << r.max_error * 1e3 << " mm; "
       << r.occupied << " occupied 1 cm cells, their distance to the true walls "
       << "mean " << r.map_mean * 1e3 << " mm, p95 " << r.map_p95 * 1e3 << " mm");
  CHECK(r.accepted >= r.scans - 2);
  CHECK(r.meanError() <= 0.005);
  CHECK(r.map_mean <= 0.01);
  CHECK(r.map_p95 <= 0.03);
  CHECK(r.occupied > 1000u);  // ~32 m of walls at 2 cm
}

TEST_CASE("SLAM, 3 DoF: the grid grows as the robot explores beyond the first scan") {
  // A corridor 30 m long, 2 m wide, seen with an 8 m laser: the first scan from one end sees
  // a quarter of it, so the rest must be added by growing the grid.
  // Its walls are off the 2 cm cell boundaries (y = 0.013 and 2.013), as real walls are: walls
  // on boundaries put every cell centre half a cell from them.
  std::vector<drl::test::Segment> walls = {{{0, 0.013}, {30, 0.013}},
                                           {{0, 2.013}, {30, 2.013}},
                                           {{0, 0.013}, {0, 2.013}},
                                           {{30, 0.013}, {30, 2.013}}};
  for (int x = 3; x < 30; x += 3)  // ribs along one wall, so the corridor has features along x
    walls.push_back({{x + 0.007, 0.013}, {x + 0.007, 0.313}});
  auto truth = [](double t) { return drl::makePose2(1.0 + 1.0 * t, 1.0, 0.0); };  // 1 m/s
  const SlamRun r = slam(walls, truth, 250, 8.0, 0.02);                           // 25 m
  WARN("SLAM in a 30 m corridor: "
       << r.accepted << "/" << r.scans << " accepted, error mean " << r.meanError() * 1e3
       << " mm, max " << r.max_error * 1e3 << " mm; grid " << r.seed_width << " x " << r.seed_height
       << " cells at the start, " << r.grid_width << " x " << r.grid_height
       << " at the end; map to walls mean " << r.map_mean * 1e3 << " mm");
  CHECK(r.grid_width > r.seed_width);
  CHECK(r.accepted >= r.scans - 2);
  CHECK(r.max_error <= 0.10);  // no wrong pose; drift along a corridor is the known weak axis
  CHECK(r.map_mean <= 0.01);
}

TEST_CASE("SLAM seed grid: the first scan's cells, and bad input refused") {
  const std::vector<Eigen::Vector3f> scan =
      drl::test::scanFrom(drl::test::roomSegments(), drl::makePose2(5.0, 3.0, 0.3), 360, 0.0, 1);
  const drl::OccupancyGrid g = drl::slamSeedGrid(scan, drl::makePose2(5.0, 3.0, 0.3), 0.05);
  CHECK(g.occupiedCount() > 200u);
  CHECK(g.occupiedCount() <= scan.size());
  int i, j;
  REQUIRE(g.cellOf({5.0, 3.0}, i, j));  // the robot is inside the grid
  CHECK(g.at(i, j) == drl::OccupancyGrid::kUnknown);
  CHECK_THROWS_WITH(drl::slamSeedGrid(std::vector<Eigen::Vector3f>(5, Eigen::Vector3f(1, 0, 0)),
                                      drl::Pose2::Identity(), 0.05),
                    Catch::Contains("valid returns"));
  CHECK_THROWS_WITH(drl::slamSeedGrid(scan, drl::Pose2::Identity(), 0.0),
                    Catch::Contains("resolution"));
}

TEST_CASE("drl_localize --slam builds the map of a simulated room and tracks in it") {
  // The synthetic room, the robot circling its centre (12 s, NAV350-like laser, noisy
  // odometry), no map given: the trajectory against the ground truth, the saved map against
  // the room's own grid.
  const drl::test::CirclingRoomRun room = drl::test::circlingRoomRun("slam_program");
  const drl::OccupancyGrid& world = room.world;
  const drl::Dataset& data = room.data;
  const auto& dir = room.dir;
  auto run = [&](const std::string& args) { return room.localize(args); };
  const std::string saved = (dir / "built.yaml").string(), traj = (dir / "slam.tum").string();
  REQUIRE(run("--slam --initial-pose '" + room.start_pose + "' --save-map '" + saved +
              "' --trajectory '" + traj + "'") == 0);
  drl::eval::EvaluationOptions eo;
  eo.sensor_updates = data.scans.at("/scan").size();
  const drl::eval::EvaluationResult e =
      drl::eval::evaluate(drl::readTumTrajectory(traj), data.ground_truth, eo);
  // The built map: its occupied cells against the room's (5 cm cells both).
  const drl::OccupancyGrid built = drl::loadOccupancyGrid(saved);
  std::size_t occupied = 0, near_wall = 0;
  for (int j = 0; j < built.height; ++j)
    for (int i = 0; i < built.width; ++i) {
      if (built.at(i, j) != drl::OccupancyGrid::kOccupied) continue;
      ++occupied;
      const Eigen::Vector2d c = built.cellCenter(i, j);
      bool near = false;
      for (int dj = -1; dj <= 1 && !near; ++dj)
        for (int di = -1; di <= 1 && !near; ++di)
          near = world.valueAt(c + Eigen::Vector2d(di, dj) * 0.05) == drl::OccupancyGrid::kOccupied;
      near_wall += near;
    }
  WARN("drl_localize --slam, simulated room: "
       << e.scored << " poses scored, error mean " << e.translation.mean * 1e3 << " mm, max "
       << e.translation.max * 1e3 << " mm; built map " << occupied << " occupied cells, "
       << near_wall << " within one cell of the room's");
  CHECK(e.scored + 2 >= data.scans.at("/scan").size());
  CHECK(e.translation.mean <= 0.005);  // the bar for a simulated SLAM run
  CHECK(occupied > 300u);
  CHECK(near_wall >= occupied - occupied / 50);  // >= 98 %
  // --slam with a map, or with a point-integration mode, is refused.
  CHECK(run("--slam --map '" + saved + "'") != 0);
  CHECK(run("--slam --map-update points-full") == 2);
}

}  // namespace test_slam
