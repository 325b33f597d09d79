#include <sys/wait.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <drl/adapters/yaml_occupancy_grid.hpp>
#include <drl/replay/dataset.hpp>
#include <drl/sim/dataset_simulator.hpp>
#include <drl/sim/free_space.hpp>
#include <drl/sim/laser_simulator.hpp>
#include <drl/sim/odometry_simulator.hpp>
#include <drl/sim/ray_caster.hpp>
#include <drl/sim/synthetic_map.hpp>
#include <drl/sim/trajectory_generator.hpp>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <random>
#include <string>

#include "test_support.hpp"

namespace test_simulation {

namespace {

using drl::makePose2;
using drl::OccupancyGrid;
using drl::Pose2;
constexpr double kPi = std::numbers::pi;

// w x h free cells of `res` metres, origin at (0, 0).
OccupancyGrid freeGrid(int w, int h, double res) {
  OccupancyGrid g;
  g.resolution = res;
  g.width = w;
  g.height = h;
  g.cells.assign(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), OccupancyGrid::kFree);
  return g;
}

// Long straight corridor 10 x 4 m at 1 cm: walls (one cell thick) at x = 0 and x = 8 and at
// the bottom and top rows.
OccupancyGrid corridor() {
  OccupancyGrid g = freeGrid(1000, 400, 0.01);
  for (int j = 0; j < g.height; ++j) {
    g.at(0, j) = OccupancyGrid::kOccupied;
    g.at(800, j) = OccupancyGrid::kOccupied;
  }
  for (int i = 0; i < g.width; ++i) {
    g.at(i, 0) = OccupancyGrid::kOccupied;
    g.at(i, g.height - 1) = OccupancyGrid::kOccupied;
  }
  return g;
}

drl::sim::LaserModel noiselessLaser() {
  drl::sim::LaserModel m = drl::sim::LaserModel::nav350();
  m.range_noise_sigma = 0.0;
  m.mount = Pose2::Identity();
  return m;
}

int runTool(const std::string& args) {
  const std::string cmd = drl::test::toolsDir() + "/drl_simulate " + args + " > /dev/null 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

TEST_CASE("ray casting on a hand-made grid hits cell boundaries exactly") {
  // 10 x 10 cells of 0.1 m; column 7 (x in [0.7, 0.8)) and row 8 (y in [0.8, 0.9)) occupied.
  OccupancyGrid g = freeGrid(10, 10, 0.1);
  for (int k = 0; k < 10; ++k) {
    g.at(7, k) = OccupancyGrid::kOccupied;
    g.at(k, 8) = OccupancyGrid::kOccupied;
  }
  using drl::sim::castRay;
  const Eigen::Vector2d o(0.25, 0.55);
  CHECK(castRay(g, o, 0.0, 10.0) == Approx(0.45).margin(1e-12));      // +x to the wall column
  CHECK(castRay(g, o, kPi / 2, 10.0) == Approx(0.25).margin(1e-12));  // +y to the wall row
  CHECK(std::isinf(castRay(g, o, kPi, 10.0)));                        // -x leaves the grid
  CHECK(std::isinf(castRay(g, o, -kPi / 2, 10.0)));
  // 45 deg from (0.25, 0.25): crosses x = 0.7 at y = 0.7, inside the occupied column.
  CHECK(castRay(g, Eigen::Vector2d(0.25, 0.25), kPi / 4, 10.0) ==
        Approx(0.45 * std::sqrt(2.0)).margin(1e-12));
  // 45 deg from (0.05, 0.35): reaches y = 0.8 (the row) at x = 0.5, before the column.
  CHECK(castRay(g, Eigen::Vector2d(0.05, 0.35), kPi / 4, 10.0) ==
        Approx(0.45 * std::sqrt(2.0)).margin(1e-12));
  // Maximum range: a wall beyond it is no return; exactly at it is a hit.
  CHECK(std::isinf(castRay(g, o, 0.0, 0.44)));
  CHECK(castRay(g, o, 0.0, 0.45 + 1e-12) == Approx(0.45).margin(1e-12));
  // Inside an occupied cell: 0. From outside the grid: clipped to it first.
  CHECK(castRay(g, Eigen::Vector2d(0.75, 0.55), 0.0, 10.0) == 0.0);
  CHECK(castRay(g, Eigen::Vector2d(-1.0, 0.55), 0.0, 10.0) == Approx(1.7).margin(1e-12));
  CHECK(std::isinf(castRay(g, Eigen::Vector2d(-1.0, 0.55), kPi, 10.0)));

  // Rotated origin: grid x axis along map +y, corner at (1, 0). The occupied column 7 is the
  // map band y in [0.7, 0.8).
  OccupancyGrid r = g;
  r.origin = makePose2(1.0, 0.0, kPi / 2);
  CHECK(castRay(r, Eigen::Vector2d(0.95, 0.1), kPi / 2, 10.0) == Approx(0.6).margin(1e-12));
}

TEST_CASE("ray casting agrees with fine ray marching on random grids") {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  OccupancyGrid g = freeGrid(40, 30, 0.05);
  g.origin = makePose2(-0.3, 0.2, 0.4);
  for (auto& c : g.cells) c = u01(rng) < 0.08 ? OccupancyGrid::kOccupied : OccupancyGrid::kFree;
  const drl::sim::RayCaster caster(g);
  int hits = 0;
  for (int k = 0; k < 300; ++k) {
    const Eigen::Vector2d o = g.origin * Eigen::Vector2d(2.0 * u01(rng), 1.5 * u01(rng));
    const double angle = 2.0 * kPi * u01(rng);
    const double r = caster.cast(o, angle, 5.0);
    // Marching with 0.1 mm steps finds the first occupied sample up to one step late, and can
    // only miss a corner clipped by less than a step.
    const Eigen::Vector2d d(std::cos(angle), std::sin(angle));
    double marched = std::numeric_limits<double>::infinity();
    for (double t = 0.0; t <= 5.0; t += 1e-4) {
      int i = 0, j = 0;
      const Eigen::Vector2d p = o + t * d;
      if (!g.cellOf(p, i, j)) break;
      if (g.at(i, j) == OccupancyGrid::kOccupied) {
        marched = t;
        break;
      }
    }
    if (std::isfinite(marched)) {
      ++hits;
      REQUIRE(r <= marched + 1e-9);
      CHECK(marched - r < 0.005);  // a longer gap is a corner graze the marcher stepped over
    } else {
      CHECK((std::isinf(r) || r > marched - 1e-3));
    }
  }
  CHECK(hits > 100);
}

TEST_CASE("static robot, no noise: every beam ends on an occupied cell of the synthetic room") {
  const OccupancyGrid room = drl::sim::makeSyntheticRoom(0.05);
  drl::sim::LaserModel m = noiselessLaser();
  m.mount = makePose2(0.25, 0.0, 0.0);
  const Pose2 base = makePose2(6.0, 4.0, 0.3);
  std::mt19937_64 rng(1);
  const drl::LaserScan scan = drl::sim::simulateScan(
      room, [&](double) { return base; }, 10.0, m, rng);
  REQUIRE(scan.ranges.size() == 1440u);
  CHECK(scan.stamp == 10.0);
  CHECK(scan.angle_increment == Approx(drl::radians(0.25)));
  CHECK(scan.intensities.empty());
  const Pose2 sensor = base * m.mount;
  for (std::size_t i = 0; i < scan.ranges.size(); ++i) {
    const float r = scan.ranges[i];
    REQUIRE(std::isfinite(r));  // a closed room: every beam returns
    const double a =
        drl::yawOf(sensor) + scan.angle_min + static_cast<double>(i) * scan.angle_increment;
    const Eigen::Vector2d p = sensor * Eigen::Vector2d(r * std::cos(a - drl::yawOf(sensor)),
                                                       r * std::sin(a - drl::yawOf(sensor)));
    int ci = 0, cj = 0;
    REQUIRE(room.cellOf(p, ci, cj));
    bool near_occupied = false;
    for (int dj = -1; dj <= 1; ++dj) {
      for (int di = -1; di <= 1; ++di) {
        near_occupied |=
            room.inside(ci + di, cj + dj) && room.at(ci + di, cj + dj) == OccupancyGrid::kOccupied;
      }
    }
    REQUIRE(near_occupied);
  }
}

TEST_CASE("range noise, range limits and REP 117 values") {
  const OccupancyGrid g = corridor();
  drl::sim::LaserModel m = noiselessLaser();
  m.beam_count = 1;
  m.range_noise_sigma = 0.05;
  std::mt19937_64 rng(3);
  const Pose2 pose = makePose2(2.0, 2.0, 0.0);  // 6 m from the wall at x = 8
  double sum = 0.0, sum2 = 0.0;
  const int n = 2000;
  for (int k = 0; k < n; ++k) {
    const double r = drl::sim::simulateScan(
                         g, [&](double) { return pose; }, 0.0, m, rng)
                         .ranges[0];
    sum += r - 6.0;
    sum2 += (r - 6.0) * (r - 6.0);
  }
  CHECK(sum / n == Approx(0.0).margin(0.005));
  CHECK(std::sqrt(sum2 / n) == Approx(0.05).epsilon(0.1));
  m.range_noise_sigma = 0.0;
  m.range_max = 5.0;  // the wall is beyond: no return
  CHECK(drl::sim::simulateScan(
            g, [&](double) { return pose; }, 0.0, m, rng)
            .ranges[0] == std::numeric_limits<float>::infinity());
  m.range_max = 250.0;
  m.range_min = 7.0;  // the wall is too close
  CHECK(drl::sim::simulateScan(
            g, [&](double) { return pose; }, 0.0, m, rng)
            .ranges[0] == -std::numeric_limits<float>::infinity());
}

TEST_CASE("moving robot: every beam is cast from the pose at its own time") {
  const OccupancyGrid g = corridor();
  const drl::sim::LaserModel m = noiselessLaser();
  const double v = 1.0;  // m/s towards the wall at x = 8
  auto moving = [&](double t) { return makePose2(2.0 + v * t, 2.0, 0.0); };
  auto parked = [&](double) { return makePose2(2.0, 2.0, 0.0); };
  std::mt19937_64 rng(1);
  const drl::LaserScan s_move = drl::sim::simulateScan(g, moving, 0.0, m, rng);
  const drl::LaserScan s_park = drl::sim::simulateScan(g, parked, 0.0, m, rng);
  const std::size_t last = s_move.ranges.size() - 1;  // 359.75 deg: almost straight ahead
  const double dt = s_move.beamTime(last) - s_move.stamp;
  CHECK(dt == Approx(1439 * 86.9e-6).epsilon(1e-6));
  // Beam 0 (straight ahead) is measured at the scan stamp: same for both.
  CHECK(s_move.ranges[0] == Approx(6.0).margin(1e-5));
  CHECK(s_park.ranges[0] == Approx(6.0).margin(1e-5));
  // The last beam left v * dt later, v * dt closer to the wall (along its slant).
  const double slant = 1.0 / std::cos(drl::radians(0.25));
  CHECK(s_park.ranges[last] - s_move.ranges[last] == Approx(v * dt * slant).margin(1e-5));
  // Beam 720 points backwards (180 deg) at half the sweep: the rear wall is v * t farther.
  const double t_mid = s_move.beamTime(720) - s_move.stamp;
  CHECK(s_move.ranges[720] - s_park.ranges[720] == Approx(v * t_mid).margin(1e-5));
}

TEST_CASE("trajectories: start from rest, speed and turn limits, velocity = pose derivative") {
  drl::sim::SpeedLimits limits;
  limits.linear = 0.5;
  limits.angular = 0.8;
  limits.acceleration = 0.5;
  const Pose2 place = makePose2(6.0, 4.0, 0.0);
  const std::vector<drl::sim::PlanarCurve> curves = {
      drl::sim::circleCurve(2.0), drl::sim::figureEightCurve(1.5),
      drl::sim::waypointCurve(drl::sim::defaultWaypointLoop(2.0), 0.5, true)};
  for (const auto& curve : curves) {
    const drl::sim::TrajectoryGenerator gen(curve, place, limits, 30.0);
    const drl::sim::MotionState s0 = gen.at(0.0);
    CHECK(s0.linear_velocity == 0.0);
    CHECK((s0.pose.translation() - gen.startPose().translation()).norm() < 1e-9);
    CHECK(gen.at(1.0).linear_velocity == Approx(0.5).margin(1e-3));  // 0.5 m/s^2 for 1 s
    const double h = 1e-4;
    for (double t = 0.05; t < 30.0; t += 0.37) {
      const drl::sim::MotionState a = gen.at(t - h), b = gen.at(t + h), c = gen.at(t);
      REQUIRE(c.linear_velocity <= 0.5 + 1e-9);
      REQUIRE(std::abs(c.angular_velocity) <= 0.8 * 1.02);
      // Non-holonomic: the motion is along the heading, at the reported speeds.
      const Eigen::Vector2d vel = (b.pose.translation() - a.pose.translation()) / (2 * h);
      REQUIRE(vel.norm() == Approx(c.linear_velocity).margin(1e-4));
      if (vel.norm() > 1e-3) {
        REQUIRE(std::abs(drl::normalizeAngle(std::atan2(vel.y(), vel.x()) - drl::yawOf(c.pose))) <
                1e-3);
      }
      const double w = drl::normalizeAngle(drl::yawOf(b.pose) - drl::yawOf(a.pose)) / (2 * h);
      REQUIRE(w == Approx(c.angular_velocity).margin(2e-3));
    }
  }
  // The circle closes: after one lap (length 4 pi) the robot is back at the start.
  const drl::sim::TrajectoryGenerator circle(drl::sim::circleCurve(2.0), place, limits, 60.0);
  CHECK(circle.lapLength() == Approx(4.0 * kPi).epsilon(1e-10));
  // Open waypoint paths end at rest on the last waypoint.
  const std::vector<Eigen::Vector2d> wps = {{3.0, 3.0}, {8.0, 3.0}, {8.0, 5.0}};
  const drl::sim::TrajectoryGenerator open(drl::sim::waypointCurve(wps, 0.5, false),
                                           Pose2::Identity(), limits, 60.0);
  const drl::sim::MotionState end = open.at(59.0);
  CHECK(end.linear_velocity == 0.0);
  CHECK((end.pose.translation() - wps.back()).norm() < 1e-9);
  CHECK(drl::yawOf(end.pose) == Approx(kPi / 2).margin(1e-9));
}

TEST_CASE("the default paths stay in the synthetic room's free space") {
  const OccupancyGrid room = drl::sim::makeSyntheticRoom(0.05);
  const drl::sim::ClearanceMap clearance(room);
  const Pose2 place = makePose2(6.0, 4.0, 0.0);
  const std::vector<drl::sim::PlanarCurve> curves = {
      drl::sim::circleCurve(2.0), drl::sim::figureEightCurve(1.5),
      drl::sim::waypointCurve(drl::sim::defaultWaypointLoop(2.0), 0.5, true)};
  for (const auto& curve : curves) {
    const drl::sim::TrajectoryGenerator gen(curve, place, drl::sim::SpeedLimits{}, 120.0);
    for (double t = 0.0; t <= 120.0; t += 0.1)
      REQUIRE(clearance.at(gen.pose(t).translation()) >= 0.5);
  }
}

TEST_CASE("odometry: exact without noise, drifting but finite with it, deterministic") {
  drl::sim::SpeedLimits limits;
  const drl::sim::TrajectoryGenerator gen(drl::sim::figureEightCurve(1.5), makePose2(6.0, 4.0, 0.0),
                                          limits, 25.0);
  auto run = [&](const drl::sim::OdometryNoise& noise, std::uint64_t seed) {
    drl::sim::OdometrySimulator odom(noise, drl::sim::makeRng(seed, 0));
    std::vector<drl::sim::OdometryReading> out;
    for (int k = 0; k <= 625; ++k) out.push_back(odom.update(k / 25.0, gen.at(k / 25.0)));
    return out;
  };
  const auto exact = run(drl::sim::OdometryNoise{}, 1);
  const Pose2 t0 = gen.pose(0.0);
  CHECK(exact.front().pose.isApprox(Pose2::Identity()));
  for (int k = 0; k <= 625; ++k) {
    const Pose2 truth = t0.inverse(Eigen::Isometry) * gen.pose(k / 25.0);
    const Pose2& o = exact[static_cast<std::size_t>(k)].pose;
    REQUIRE((o.translation() - truth.translation()).norm() < 1e-9);
    REQUIRE(std::abs(drl::normalizeAngle(drl::yawOf(o) - drl::yawOf(truth))) < 1e-9);
    REQUIRE(exact[static_cast<std::size_t>(k)].linear_velocity == gen.at(k / 25.0).linear_velocity);
  }
  const auto noisy = run(drl::sim::OdometryNoise::fromLevel(0.02), 1);
  const Pose2 truth_end = t0.inverse(Eigen::Isometry) * gen.pose(25.0);
  const double drift = (noisy.back().pose.translation() - truth_end.translation()).norm();
  CHECK(drl::isFinite(noisy.back().pose));
  CHECK(drift > 1e-3);
  CHECK(drift < 1.0);  // ~11 m driven with 1-2 % errors
  const auto again = run(drl::sim::OdometryNoise::fromLevel(0.02), 1);
  const auto other = run(drl::sim::OdometryNoise::fromLevel(0.02), 2);
  bool identical = true, differs = false;
  for (std::size_t k = 0; k < noisy.size(); ++k) {
    identical &= noisy[k].pose.matrix() == again[k].pose.matrix() &&
                 noisy[k].linear_velocity == again[k].linear_velocity;
    differs |= noisy[k].pose.matrix() != other[k].pose.matrix();
  }
  CHECK(identical);
  CHECK(differs);
  // A parked robot has parked odometry, however noisy.
  drl::sim::OdometrySimulator parked(drl::sim::OdometryNoise::fromLevel(0.05),
                                     drl::sim::makeRng(1, 0));
  drl::sim::MotionState still;
  still.pose = makePose2(1.0, 2.0, 0.5);
  for (int k = 0; k < 50; ++k) parked.update(k * 0.04, still);
  CHECK(parked.update(2.0, still).pose.isApprox(Pose2::Identity()));
}

TEST_CASE("writeOccupancyGrid round-trips through loadOccupancyGrid") {
  const auto dir = drl::test::scratchDir("sim_map_roundtrip");
  const OccupancyGrid room = drl::sim::makeSyntheticRoom(0.05);
  CHECK(room.width == 260);
  CHECK(room.height == 180);
  drl::writeOccupancyGrid(room, (dir / "room.yaml").string());
  REQUIRE(std::filesystem::exists(dir / "room.pgm"));
  const OccupancyGrid back = drl::loadOccupancyGrid((dir / "room.yaml").string());
  CHECK(back.width == room.width);
  CHECK(back.height == room.height);
  CHECK(back.resolution == room.resolution);
  CHECK(back.origin.matrix() == room.origin.matrix());
  CHECK(back.cells == room.cells);
  std::size_t unknown = 0, free = 0;
  for (auto c : room.cells) {
    unknown += c == OccupancyGrid::kUnknown;
    free += c == OccupancyGrid::kFree;
  }
  CHECK(unknown > 0);
  CHECK(free > 30000);

  // Odd resolution and a rotated origin.
  OccupancyGrid g = freeGrid(7, 5, 0.037);
  g.origin = makePose2(-1.25, 3.5, 0.3);
  g.at(6, 4) = OccupancyGrid::kOccupied;
  g.at(0, 0) = OccupancyGrid::kUnknown;
  drl::writeOccupancyGrid(g, (dir / "small.yaml").string());
  const OccupancyGrid b = drl::loadOccupancyGrid((dir / "small.yaml").string());
  CHECK(b.cells == g.cells);
  CHECK(b.resolution == g.resolution);
  CHECK(b.origin.translation() == g.origin.translation());
  CHECK(drl::yawOf(b.origin) == Approx(0.3).margin(1e-15));
}

TEST_CASE("simulated dataset: contents, timing and determinism") {
  const OccupancyGrid room = drl::sim::makeSyntheticRoom(0.05);
  const drl::sim::TrajectoryGenerator gen(drl::sim::circleCurve(2.0), makePose2(6.0, 4.0, 0.0),
                                          drl::sim::SpeedLimits{}, 3.0);
  drl::sim::SimulationConfig cfg;
  cfg.duration = 3.0;
  cfg.lasers.push_back(drl::sim::rearLaser());
  const drl::Dataset ds = drl::sim::simulateDataset(room, drl::sim::motionOf(gen), cfg);
  REQUIRE(ds.scans.count("/scan"));
  REQUIRE(ds.scans.count("/scan_back"));
  CHECK(ds.scans.at("/scan").size() == 24u);        // 8 Hz
  CHECK(ds.scans.at("/scan_back").size() == 120u);  // 40 Hz
  CHECK(ds.scans.at("/scan_back").front().ranges.size() == 1081u);
  // 25 Hz from 0 s to the end of the last /scan sweep (2.875 + 0.12505 s): 77 samples.
  CHECK(ds.odometry.at("/odom").size() == 77u);
  CHECK(ds.ground_truth_frame == "map");
  const drl::LaserScan& last = ds.scans.at("/scan").back();
  CHECK(last.endTime() <= ds.odometry.at("/odom").back().stamp);
  // Ground truth at every odometry and every scan stamp.
  auto hasStamp = [&](double t) {
    for (const auto& p : ds.ground_truth) {
      if (std::abs(p.stamp - t) < 1e-9) return true;
    }
    return false;
  };
  for (const auto& s : ds.scans.at("/scan_back")) REQUIRE(hasStamp(s.stamp));
  for (const auto& o : ds.odometry.at("/odom")) REQUIRE(hasStamp(o.stamp));
  // The transform tree reproduces the odometry, and map <- odom is the initial pose.
  drl::TransformBuffer tf;
  ds.fillTransformBuffer(tf);
  const double t = cfg.start_time + 1.5;
  CHECK(tf.lookup("base_footprint", "base_laser_back_link", t)
            .isApprox(drl::toPose3(drl::sim::LaserModel::hokuyoRear().mount)));
  CHECK(tf.canTransform(tf.frameId("odom"), tf.frameId("base_laser_link"), last.endTime()));
  // Determinism: the same seed gives the same data, another seed different noise.
  const drl::Dataset again = drl::sim::simulateDataset(room, drl::sim::motionOf(gen), cfg);
  CHECK(again.scans.at("/scan_back").back().ranges == ds.scans.at("/scan_back").back().ranges);
  CHECK(again.odometry.at("/odom").back().pose.matrix() ==
        ds.odometry.at("/odom").back().pose.matrix());
  cfg.seed = 2;
  const drl::Dataset other = drl::sim::simulateDataset(room, drl::sim::motionOf(gen), cfg);
  CHECK(other.scans.at("/scan").back().ranges != ds.scans.at("/scan").back().ranges);
  // A path through a wall is refused.
  const drl::sim::TrajectoryGenerator bad(drl::sim::circleCurve(3.0), makePose2(2.0, 2.0, 0.0),
                                          drl::sim::SpeedLimits{}, 3.0);
  cfg.duration = 30.0;
  CHECK_THROWS_AS(drl::sim::simulateDataset(room, drl::sim::motionOf(bad), cfg),
                  drl::sim::FreeSpaceError);
}

TEST_CASE("a circle is found in the free space of the Jarvis map") {
  DRL_REQUIRE_SHARED(yaml, "datasets/jarvis/i-108_10mm.yaml");
  const OccupancyGrid g = drl::loadOccupancyGrid(yaml);
  const drl::sim::ClearanceMap clearance(g);
  const auto found = drl::sim::findPathPlacement(
      clearance, [](double r) { return drl::sim::circleCurve(r); }, 2.0, 0.5, 0.3);
  REQUIRE(found);
  CHECK(found->radius == 2.0);
  CHECK(found->min_clearance >= 0.3);
  // The recording's start pose (14.937, 6.079, 3.110) also starts a radius-2 circle in free space.
  const drl::sim::PlanarCurve c = drl::sim::circleCurve(2.0);
  const Pose2 place = makePose2(14.937, 6.079, 3.110) * c.startPose().inverse(Eigen::Isometry);
  const drl::sim::TrajectoryGenerator gen(c, place, drl::sim::SpeedLimits{}, 30.0);
  for (double t = 0.0; t <= 30.0; t += 0.1) REQUIRE(clearance.at(gen.pose(t).translation()) > 0.3);
}

TEST_CASE("drl_simulate writes a readable dataset") {
  const auto dir = drl::test::scratchDir("sim_tool");
  const std::string out = (dir / "run").string();
  REQUIRE(runTool(out + " --synthetic-map --duration 5 --seed 3") == 0);
  const drl::Dataset ds = drl::readDataset(out);
  REQUIRE(ds.scans.count("/scan"));
  const auto& scans = ds.scans.at("/scan");
  CHECK(scans.size() == 40u);  // 5 s at 8 Hz
  CHECK(scans.front().ranges.size() == 1440u);
  CHECK(scans.front().frame_id == "base_laser_link");
  CHECK(scans.front().time_increment == Approx(86.9e-6));
  CHECK(ds.ground_truth.size() >= 126u);
  CHECK(ds.ground_truth_frame == "map");
  CHECK(ds.source.rfind("drl_simulate ", 0) == 0);
  bool odom_tf = false, laser_tf = false;
  for (const auto& t : ds.transforms) {
    odom_tf |= t.parent == "odom" && t.child == "base_footprint" && !t.is_static;
    laser_tf |= t.parent == "base_footprint" && t.child == "base_laser_link" && t.is_static;
  }
  CHECK(odom_tf);
  CHECK(laser_tf);
  CHECK(ds.odometry.count("/odom"));
  CHECK(std::filesystem::exists(dir / "run" / "map.yaml"));
  CHECK(std::filesystem::exists(dir / "run" / "map.pgm"));
  std::ifstream info(dir / "run" / "simulation.txt");
  std::string line, initial;
  while (std::getline(info, line)) {
    if (line.rfind("initial_pose ", 0) == 0) initial = line;
  }
  CHECK(initial == "initial_pose 6 2 0");  // bottom of the circle around (6, 4), heading +x

  // Errors exit with status 2.
  CHECK(runTool(out + " --bogus") == 2);
  CHECK(runTool(out + " --map " + (dir / "missing.yaml").string()) == 2);
  CHECK(runTool(out + " --center '2 2' --radius 3") == 2);  // through the walls
  CHECK(runTool(out + " --path spiral") == 2);
}

}  // namespace test_simulation
