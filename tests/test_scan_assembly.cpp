#include <catch2/catch.hpp>
#include <cmath>
#include <drl/sensors/ring_buffer.hpp>
#include <drl/sensors/scan_assembler.hpp>
#include <numbers>
#include <vector>

namespace test_scan_assembly {

namespace {

// Robot in uniform motion on an arc (v m/s forward, w rad/s), starting at the origin.
drl::Pose2 basePoseAt(double t, double v, double w) {
  if (std::abs(w) < 1e-12) return drl::makePose2(v * t, 0.0, 0.0);
  const double th = w * t;
  return drl::makePose2(v / w * std::sin(th), v / w * (1.0 - std::cos(th)), th);
}

const drl::Pose3 kBaseToLaser = drl::makePose3(0.194, 0.0, 2.0, 0.0, 0.0, 0.0);
constexpr double kWallX = 5.0;

struct Scene {
  drl::TransformBuffer tf;
  drl::LaserScan scan;
  double v = 0.5, w = 0.5;
};

// A NAV350-like scan (1440 beams, 360 degrees, 86.9 us per beam) of the wall x = kWallX, each
// beam ray-cast from the laser pose at that beam's own time. Odometry at 25 Hz, exact.
Scene makeScene(double v, double w, double scan_start = 1.0) {
  Scene s;
  s.v = v;
  s.w = w;
  s.tf.setStatic("base_footprint", "laser", kBaseToLaser);
  for (int k = 0; k <= 100; ++k) {
    const double t = 0.04 * k;
    s.tf.add("odom", "base_footprint", t, drl::toPose3(basePoseAt(t, v, w)));
  }
  drl::LaserScan& scan = s.scan;
  scan.stamp = scan_start;
  scan.frame_id = "laser";
  scan.angle_min = 0.0f;
  scan.angle_increment = static_cast<float>(drl::radians(0.25));
  scan.angle_max = scan.angle_increment * 1439;
  scan.time_increment = 86.9e-6f;
  scan.range_min = 0.5f;
  scan.range_max = 250.0f;
  scan.ranges.resize(1440);
  for (std::size_t i = 0; i < 1440; ++i) {
    const double t = scan.beamTime(i);
    const drl::Pose3 laser = drl::toPose3(basePoseAt(t, v, w)) * kBaseToLaser;
    const double a = scan.angle_min + static_cast<double>(i) * scan.angle_increment;
    const Eigen::Vector3d d =
        laser.linear() *
        Eigen::Vector3d(std::cos(static_cast<float>(a)), std::sin(static_cast<float>(a)), 0.0);
    const Eigen::Vector3d o = laser.translation();
    if (d.x() > 0.3) {
      scan.ranges[i] = static_cast<float>((kWallX - o.x()) / d.x());
    } else {
      scan.ranges[i] = std::numeric_limits<float>::quiet_NaN();  // no return
    }
  }
  return s;
}

// Largest distance of the assembled points (base frame at the scan stamp) from the wall.
double maxWallError(const Scene& s, const drl::PointCloud& cloud) {
  const drl::Pose3 odom_base = drl::toPose3(basePoseAt(s.scan.stamp, s.v, s.w));
  double worst = 0.0;
  for (const auto& p : cloud.points) {
    const Eigen::Vector3d q = odom_base * p.cast<double>();
    worst = std::max(worst, std::abs(q.x() - kWallX));
  }
  return worst;
}

/// maxWallError of the scene's scan assembled with `config`.
double assembledWallError(const Scene& s, const drl::ScanAssemblyConfig& config) {
  drl::ScanAssembler assembler(config);
  drl::PointCloud cloud;
  assembler.assemble(s.scan, s.tf, cloud);
  return maxWallError(s, cloud);
}

}  // namespace

TEST_CASE("de-skewed points of a moving robot lie on the wall, naive ones do not") {
  const Scene s = makeScene(0.5, 0.5);
  drl::PointCloud cloud;

  drl::ScanAssembler exact({.deskew = true, .deskew_knot_interval = 0.0});
  REQUIRE(exact.assemble(s.scan, s.tf, cloud) > 400);
  CHECK(maxWallError(s, cloud) < 0.001);
  for (const auto& p : cloud.points) REQUIRE(p.z() == Approx(2.0).margin(1e-5));

  CHECK(assembledWallError(s, {.deskew = true, .deskew_knot_interval = 0.005}) < 0.001);
  // The robot moves 6 cm and turns 3.6 degrees during the scan: far off the wall.
  CHECK(assembledWallError(s, {.deskew = false}) > 0.02);
}

TEST_CASE("de-skew of a robot driving straight at 1 m/s") {
  const Scene s = makeScene(1.0, 0.0);
  CHECK(assembledWallError(s, {}) < 0.001);  // the default configuration de-skews
  CHECK(assembledWallError(s, {.deskew = false}) > 0.05);
}

TEST_CASE("invalid beams and range cut-offs are dropped") {
  Scene s = makeScene(0.0, 0.0);
  drl::PointCloud cloud;
  drl::ScanAssembler all;
  const std::size_t valid = all.assemble(s.scan, s.tf, cloud);
  REQUIRE(valid > 0);
  s.scan.ranges[0] = std::numeric_limits<float>::infinity();
  s.scan.ranges[1] = -std::numeric_limits<float>::infinity();
  s.scan.ranges[2] = 0.2f;    // below range_min
  s.scan.ranges[3] = 250.0f;  // at range_max (saturated)
  s.scan.ranges[4] = 6.0f;    // kept
  const std::size_t after = all.assemble(s.scan, s.tf, cloud);
  CHECK(after == valid - 4);  // beams 0..4 were all valid wall hits before
  for (const auto& p : cloud.points) REQUIRE(p.allFinite());

  drl::ScanAssembler cut({.max_range = 5.5f});
  cut.assemble(s.scan, s.tf, cloud);
  for (const auto& p : cloud.points) {
    REQUIRE((p - kBaseToLaser.translation().cast<float>()).norm() <= 5.5f + 1e-4f);
  }
  drl::ScanAssembler margin({.range_min_margin = 4.5f});  // keep only r > 0.5 + 4.5
  margin.assemble(s.scan, s.tf, cloud);
  for (const auto& p : cloud.points) {
    REQUIRE((p - kBaseToLaser.translation().cast<float>()).norm() > 5.0f - 1e-4f);
  }

  for (auto& r : s.scan.ranges) r = std::numeric_limits<float>::quiet_NaN();
  CHECK(all.assemble(s.scan, s.tf, cloud) == 0);
  CHECK(cloud.empty());
}

TEST_CASE("beams with no return give their far ends when asked, NaN beams give nothing") {
  Scene s = makeScene(0.0, 0.0);
  // The beams that miss the wall in turn: +inf (REP 117: nothing within range), range_max
  // (how some drivers say it) and NaN (an error, not free space).
  std::size_t nothing = 0, missed = 0;
  for (float& r : s.scan.ranges) {
    if (!std::isnan(r)) continue;
    const std::size_t kind = missed++ % 3;
    if (kind == 0) r = std::numeric_limits<float>::infinity();
    if (kind == 1) r = s.scan.range_max;
    nothing += kind < 2;
  }
  REQUIRE(nothing > 100);
  drl::PointCloud plain, cloud;
  std::vector<Eigen::Vector3f> ends;
  drl::ScanAssembler without;
  without.append(s.scan, s.tf, s.scan.stamp, plain, &ends);
  CHECK(ends.empty());  // no_return_range 0: off
  drl::ScanAssembler with({.no_return_range = 8.0f});
  with.append(s.scan, s.tf, s.scan.stamp, cloud, &ends);
  CHECK(cloud.size() == plain.size());  // the points are the same
  CHECK(ends.size() == nothing);        // the wall's beams span the scan: every one is between
  const Eigen::Vector3f laser = kBaseToLaser.translation().cast<float>();
  for (const Eigen::Vector3f& e : ends) {
    REQUIRE(e.allFinite());
    CHECK((e - laser).norm() == Approx(8.0f).epsilon(1e-5));
    CHECK(e.x() - laser.x() < 0.3f * 8.0f + 1e-3f);  // along a beam that missed the wall
  }
}

TEST_CASE("scan outside the odometry time range is an error, not extrapolation") {
  const Scene s = makeScene(0.5, 0.0, 3.999);  // ends after the last odometry sample at 4.0 s
  drl::PointCloud cloud;
  drl::ScanAssembler a;
  CHECK_THROWS_AS(a.assemble(s.scan, s.tf, cloud), drl::TransformError);
}

TEST_CASE("two lasers merge into one cloud in the base frame") {
  Scene s = makeScene(0.3, 0.2);
  s.tf.setStatic("base_footprint", "laser_back",
                 drl::makePose3(-0.3, 0.0, 0.1, 0.0, 0.0, std::numbers::pi));
  drl::LaserScan back;
  back.stamp = s.scan.stamp + 0.01;
  back.frame_id = "laser_back";
  back.angle_min = static_cast<float>(-std::numbers::pi / 2);
  back.angle_increment = static_cast<float>(drl::radians(1.0));
  back.angle_max = back.angle_min + 180 * back.angle_increment;
  back.time_increment = 1e-4f;
  back.range_min = 0.1f;
  back.range_max = 30.0f;
  back.ranges.assign(181, 2.0f);  // a circle of radius 2 m around the back laser
  drl::ScanAssembler assembler;
  drl::PointCloud merged;
  const double reference = back.endTime();
  const std::size_t a = assembler.append(s.scan, s.tf, reference, merged);
  const std::size_t b = assembler.append(back, s.tf, reference, merged);
  CHECK(b == 181);
  CHECK(merged.size() == a + b);
  // Back-laser points are 2 m from the back laser's position at their own time, which in the
  // base frame at the reference time is close to (-0.3, 0, 0.1).
  for (std::size_t i = a; i < merged.size(); ++i) {
    const Eigen::Vector3f rel = merged.points[i] - Eigen::Vector3f(-0.3f, 0.0f, 0.1f);
    REQUIRE(rel.norm() == Approx(2.0).margin(0.02));
    REQUIRE(merged.points[i].x() < -0.25f);  // behind the robot
  }
}

TEST_CASE("ring buffer keeps the most recent elements") {
  drl::RingBuffer<int> ring(3);
  CHECK(ring.empty());
  for (int i = 1; i <= 5; ++i) ring.push(i);
  CHECK(ring.full());
  CHECK(ring.size() == 3);
  CHECK(ring[0] == 3);
  CHECK(ring[2] == 5);
  int sum = 0;
  ring.forEach([&](int v) { sum += v; });
  CHECK(sum == 12);
  ring.clear();
  CHECK(ring.size() == 0);
  CHECK_THROWS(drl::RingBuffer<int>(0));
}

}  // namespace test_scan_assembly
