#include <catch2/catch.hpp>
#include <cmath>
#include <drl/core/cloud_traits.hpp>
#include <drl/core/floor_to_int.hpp>
#include <drl/core/point_cloud.hpp>
#include <drl/core/pose.hpp>
#include <drl/core/transform_buffer.hpp>
#include <numbers>
#include <random>

namespace test_core {

TEST_CASE("floorToInt is std::floor for every float the voxel keys can meet") {
  // Integers, their neighbours, halves, and values where float spacing exceeds 1 (2^24 and up).
  std::vector<float> values = {0.0f,          -0.0f,         0.5f,          -0.5f,
                               1e-30f,        -1e-30f,       16777216.0f,   -16777216.0f,
                               16777217.0f,   -16777218.0f,  1073741823.0f, -1073741824.0f,
                               2147483520.0f, -2147483648.0f};
  for (int i = -40; i <= 40; ++i) {
    const float f = static_cast<float>(i) * 0.25f;
    values.push_back(f);
    values.push_back(std::nextafter(f, 1e9f));
    values.push_back(std::nextafter(f, -1e9f));
  }
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> wide(-3.0e8f, 3.0e8f), narrow(-100.0f, 100.0f);
  for (int i = 0; i < 20000; ++i) {
    values.push_back(wide(rng));
    values.push_back(narrow(rng));
  }
  std::size_t wrong = 0;
  for (const float v : values)
    if (drl::floorToInt(v) != static_cast<std::int32_t>(std::floor(v))) ++wrong;
  CHECK(wrong == 0u);
}

TEST_CASE("SE(2) and SE(3) helpers round-trip") {
  const drl::Pose2 p = drl::makePose2(1.0, -2.0, 3.0);
  CHECK(drl::yawOf(p) == Approx(3.0));
  const drl::Pose3 q = drl::toPose3(p);
  CHECK(q.translation().z() == 0.0);
  CHECK(drl::yawOf(q) == Approx(3.0));
  const drl::Pose2 back = drl::toPose2(q);
  CHECK((back.matrix() - p.matrix()).norm() < 1e-12);
  CHECK(drl::normalizeAngle(3.0 * std::numbers::pi) == Approx(std::numbers::pi));
  CHECK(drl::normalizeAngle(-0.5) == Approx(-0.5));
  const drl::Pose3 r = drl::makePose3(1, 2, 3, 0.1, -0.2, 0.3);
  CHECK(drl::rotationAngle((r.linear().transpose() * r.linear())) == Approx(0.0).margin(1e-9));
}

TEST_CASE("interpolate is linear in translation and slerp in rotation") {
  const drl::Pose3 a = drl::makePose3(0, 0, 0, 0, 0, 0);
  const drl::Pose3 b = drl::makePose3(2, 4, 0, 0, 0, 1.0);
  const drl::Pose3 m = drl::interpolate(a, b, 0.25);
  CHECK(m.translation().x() == Approx(0.5));
  CHECK(m.translation().y() == Approx(1.0));
  CHECK(drl::yawOf(m) == Approx(0.25));
}

TEST_CASE("cloud traits accept vectors and Eigen matrices without copies") {
  std::vector<Eigen::Vector3d> vd{{1, 2, 3}, {4, 5, 6}};
  std::vector<Eigen::Vector3f> vf{{1, 2, 3}};
  Eigen::Matrix3Xf m3n(3, 2);
  m3n << 1, 4, 2, 5, 3, 6;
  Eigen::MatrixX3d mn3(2, 3);
  mn3 << 1, 2, 3, 4, 5, 6;
  static_assert(drl::Cloud<decltype(vd)> && drl::Cloud<decltype(vf)>);
  static_assert(drl::Cloud<Eigen::Matrix3Xf> && drl::Cloud<Eigen::MatrixX3d>);
  static_assert(drl::Cloud<Eigen::Map<const Eigen::Matrix3Xf>>);
  static_assert(!drl::CloudWithNormals<decltype(vd)>);
  static_assert(drl::CloudWithNormals<drl::PointCloud>);
  CHECK(drl::cloudSize(vd) == 2);
  CHECK(drl::cloudPoint(vd, 1).isApprox(Eigen::Vector3f(4, 5, 6)));
  CHECK(drl::cloudPoint(m3n, 1).isApprox(Eigen::Vector3f(4, 5, 6)));
  CHECK(drl::cloudPoint(mn3, 1).isApprox(Eigen::Vector3f(4, 5, 6)));
  const Eigen::Map<const Eigen::Matrix3Xf> map(m3n.data(), 3, 2);
  CHECK(drl::cloudPoint(map, 0).isApprox(Eigen::Vector3f(1, 2, 3)));
  CHECK_FALSE(drl::cloudHasNormals(vd));
}

TEST_CASE("transform buffer interpolates along a chain and refuses extrapolation") {
  drl::TransformBuffer tf;
  tf.setStatic("base", "laser", drl::makePose3(0.5, 0, 2.0, 0, 0, 0));
  tf.add("odom", "base", 10.0, drl::toPose3(drl::makePose2(0, 0, 0)));
  tf.add("odom", "base", 12.0, drl::toPose3(drl::makePose2(2, 0, std::numbers::pi / 2)));
  tf.add("/odom", "/base", 11.0,
         drl::toPose3(drl::makePose2(1, 0, std::numbers::pi / 4)));  // out of order, leading '/'

  const drl::Pose3 odom_laser = tf.lookup("odom", "laser", 11.5);
  // base at t=11.5: x = 1.5, yaw = 3pi/8 ; laser is 0.5 ahead of base along its heading.
  const double yaw = 3 * std::numbers::pi / 8;
  CHECK(odom_laser.translation().x() == Approx(1.5 + 0.5 * std::cos(yaw)));
  CHECK(odom_laser.translation().y() == Approx(0.5 * std::sin(yaw)));
  CHECK(odom_laser.translation().z() == Approx(2.0));
  CHECK(drl::yawOf(odom_laser) == Approx(yaw));

  // Inverse direction gives the inverse transform.
  const drl::Pose3 laser_odom = tf.lookup("laser", "odom", 11.5);
  CHECK((laser_odom * odom_laser).matrix().isIdentity(1e-12));

  CHECK_THROWS_AS(tf.lookup("odom", "laser", 9.99), drl::TransformError);
  CHECK_THROWS_AS(tf.lookup("odom", "laser", 12.01), drl::TransformError);
  CHECK_THROWS_AS(tf.lookup("odom", "nowhere", 11.0), drl::TransformError);
  tf.tolerance = 0.05;
  CHECK_NOTHROW(tf.lookup("odom", "laser", 12.01));

  tf.add("world", "elsewhere", 0.0, drl::Pose3::Identity());
  CHECK_THROWS_AS(tf.lookup("odom", "elsewhere", 11.0), drl::TransformError);
  CHECK_THROWS_AS(tf.add("laser", "odom", 11.0, drl::Pose3::Identity()),
                  drl::TransformError);  // cycle
  drl::Pose3 bad = drl::Pose3::Identity();
  bad.translation().x() = std::nan("");
  CHECK_THROWS_AS(tf.add("odom", "base", 13.0, bad), drl::TransformError);
}

TEST_CASE("time-travel lookup through a fixed frame") {
  drl::TransformBuffer tf;
  tf.add("odom", "base", 0.0, drl::toPose3(drl::makePose2(0, 0, 0)));
  tf.add("odom", "base", 1.0, drl::toPose3(drl::makePose2(1, 0, 0)));
  const auto base = tf.frameId("base");
  const auto odom = tf.frameId("odom");
  // A point fixed in base at t=1 seen from base at t=0 is 1 m further ahead.
  const drl::Pose3 t = tf.lookup(base, 0.0, base, 1.0, odom);
  CHECK(t.translation().x() == Approx(1.0));
}

}  // namespace test_core
