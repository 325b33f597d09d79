#include <catch2/catch.hpp>
#include <drl/filters/grid_map_normals.hpp>
#include <drl/filters/random_sample.hpp>
#include <drl/filters/voxel_grid.hpp>
#include <drl/registration/icp_2d.hpp>
#include <drl/search/kdtree.hpp>
#include <drl/search/lookup_grid.hpp>
#include <drl/validation/euclidean_validator.hpp>

#include "planar_scene.hpp"

namespace test_registration_2d {

namespace {

std::vector<Eigen::Vector2f> toPlanar(const std::vector<Eigen::Vector3f>& in) {
  std::vector<Eigen::Vector2f> out;
  for (const auto& p : in) out.emplace_back(p.x(), p.y());
  return out;
}

double translationError(const drl::Pose3& a, const drl::Pose2& b) {
  return (drl::toPose2(a).translation() - b.translation()).norm();
}
double yawError(const drl::Pose3& a, const drl::Pose2& b) {
  return std::abs(drl::normalizeAngle(drl::yawOf(a) - drl::yawOf(b)));
}

}  // namespace

TEST_CASE("kd-tree and lookup grid find the same nearest neighbours as brute force") {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.0f, 5.0f);
  std::vector<Eigen::Vector2f> pts(2000);
  for (auto& p : pts) p = {u(rng), u(rng)};
  drl::KdTree2 tree;
  tree.build(pts, 0.3f);
  drl::LookupGrid2 grid;
  grid.resolution = 0.01f;
  grid.build(pts, 0.3f);
  int agree = 0, total = 0;
  for (int k = 0; k < 2000; ++k) {
    const Eigen::Vector2f q(u(rng) * 1.2f - 0.5f, u(rng) * 1.2f - 0.5f);
    float best = 1e9f;
    int bi = -1;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const float d = (pts[i] - q).squaredNorm();
      if (d < best) best = d, bi = static_cast<int>(i);
    }
    const bool in_range = best <= 0.09f;
    const drl::Nearest t = tree.nearest(q);
    REQUIRE(t.found() == in_range);
    if (in_range) {
      REQUIRE(t.index == bi);
      REQUIRE(t.squared_distance == Approx(best));
    }
    const drl::Nearest g = grid.nearest(q);
    if (g.found()) {
      // The grid's point is within a cell diagonal of the true nearest distance.
      REQUIRE(std::sqrt(g.squared_distance) <= std::sqrt(best) + 0.0142f);
      ++total;
      agree += g.index == bi;
    } else {
      REQUIRE(std::sqrt(best) > 0.3f - 0.0142f);
    }
  }
  CHECK(agree > 0.9 * total);
  CHECK_FALSE(grid.nearest(Eigen::Vector2f(std::nanf(""), 1.0f)).found());
  CHECK_FALSE(tree.nearest(Eigen::Vector2f(100.0f, 100.0f)).found());
}

TEST_CASE("grid map normals are perpendicular to walls and face free space") {
  const auto segs = drl::test::roomSegments();
  const drl::OccupancyGrid g = drl::test::rasterize(segs);
  const drl::PlanarMapCloud m = drl::planarMapFromGrid(g, 0.05);
  REQUIRE(m.points.size() == m.normals.size());
  int checked = 0;
  for (std::size_t i = 0; i < m.points.size(); ++i) {
    const auto& p = m.points[i];
    // Points on the bottom outer wall (y ~ 0), away from corners: normal must be +y (inside).
    if (std::abs(p.y()) < 0.01f && p.x() > 0.5f && p.x() < 9.5f) {
      REQUIRE(m.normals[i].y() > 0.99f);
      ++checked;
    }
  }
  CHECK(checked > 500);
}

template <class Objective, class Search>
void checkRecoversOffset(double noise) {
  const auto segs = drl::test::roomSegments();
  const drl::OccupancyGrid g = drl::test::rasterize(segs);
  auto map = drl::PlanarMap<Search>::fromCloud(drl::planarMapFromGrid(g), 1.0f);
  const drl::Pose2 truth = drl::makePose2(4.0, 2.5, 0.4);
  auto source = toPlanar(drl::test::scanFrom(segs, truth, 720, noise));
  // No wall-time limit here: the result must not depend on how loaded the machine is.
  drl::Icp2<Objective> icp(
      {.max_correspondence_distance = 1.0f, .max_iterations = 100, .max_time = 1e9});
  const drl::Pose3 guess = drl::toPose3(drl::makePose2(4.25, 2.35, 0.4 + drl::radians(6.0)));
  const drl::RegistrationResult r = icp.align(map, source, guess);
  INFO("termination " << drl::toString(r.termination) << " iterations " << r.iterations);
  REQUIRE(r.usable());
  CHECK(translationError(r.pose, truth) < (noise > 0 ? 0.01 : 0.005));
  CHECK(yawError(r.pose, truth) < drl::radians(noise > 0 ? 0.3 : 0.2));
  CHECK(r.pose.translation().z() == 0.0);
  // Exactly planar: no roll or pitch.
  CHECK(r.pose.linear()(2, 2) == Approx(1.0));
}

TEST_CASE("ICP recovers a known SE(2) offset") {
  SECTION("point-to-line, lookup grid") {
    checkRecoversOffset<drl::PointToLine, drl::LookupGrid2>(0.0);
  }
  SECTION("point-to-line, kd-tree") { checkRecoversOffset<drl::PointToLine, drl::KdTree2>(0.0); }
  SECTION("point-to-point, lookup grid") {
    checkRecoversOffset<drl::PointToPoint, drl::LookupGrid2>(0.0);
  }
  SECTION("point-to-point, kd-tree") { checkRecoversOffset<drl::PointToPoint, drl::KdTree2>(0.0); }
  SECTION("point-to-line with 1 cm range noise") {
    checkRecoversOffset<drl::PointToLine, drl::LookupGrid2>(0.01);
  }
}

TEST_CASE("degenerate and empty inputs do not produce a pose") {
  const auto segs = drl::test::roomSegments();
  auto map = drl::PlanarMap<>::fromCloud(drl::planarMapFromGrid(drl::test::rasterize(segs)), 1.0f);
  drl::Icp2<drl::PointToLine> icp;
  const drl::Pose3 guess = drl::toPose3(drl::makePose2(4, 2.5, 0));
  CHECK(icp.align(map, {}, guess).termination == drl::Termination::InvalidInput);
  std::vector<Eigen::Vector2f> far{{100, 100}, {101, 100}};
  CHECK(icp.align(map, std::vector<Eigen::Vector2f>(20, Eigen::Vector2f(100, 100)), guess)
            .termination == drl::Termination::TooFewCorrespondences);
  // Points on a single straight wall only constrain one direction.
  std::vector<Eigen::Vector2f> wall;
  for (int i = 0; i < 100; ++i)
    wall.emplace_back(-1.0f + 0.02f * i, -2.5f);  // the y = 0 wall seen from (4, 2.5)
  const auto r = icp.align(map, wall, guess);
  CHECK(r.termination == drl::Termination::Degenerate);
  drl::Pose3 bad = guess;
  bad.translation().x() = std::nan("");
  CHECK(icp.align(map, wall, bad).termination == drl::Termination::InvalidInput);
}

TEST_CASE("validator metrics and thresholds") {
  const auto segs = drl::test::roomSegments();
  auto map = drl::PlanarMap<>::fromCloud(drl::planarMapFromGrid(drl::test::rasterize(segs)), 1.0f);
  const drl::Pose2 truth = drl::makePose2(4.0, 2.5, 0.4);
  auto source = toPlanar(drl::test::scanFrom(segs, truth, 720, 0.0));
  drl::RegistrationResult reg;
  reg.termination = drl::Termination::Converged;
  reg.pose = drl::toPose3(truth);
  drl::EuclideanValidator v;
  drl::ValidationConfig c{.min_inlier_angular_coverage = 0.9};
  const auto ok = v.validate(c, reg, map, source, reg.pose, std::nullopt);
  CHECK(ok.accepted);
  CHECK(ok.inlier_ratio > 0.99);
  CHECK(ok.inlier_rmse < 0.01);
  CHECK(ok.inlier_angular_coverage == Approx(1.0));
  CHECK(ok.outlier_angular_dominance == Approx(0.0));

  // Wrong pose: 0.3 m off diagonally and 5 degrees.
  reg.pose = drl::toPose3(drl::makePose2(4.3, 2.8, 0.4 + drl::radians(5.0)));
  const auto bad = v.validate(c, reg, map, source, reg.pose, std::nullopt);
  CHECK_FALSE(bad.accepted);
  CHECK((bad.reasons & drl::kRejectInlierRatio));

  // Correct pose but far from the guess and from the last pose.
  reg.pose = drl::toPose3(truth);
  const drl::Pose3 far_guess = drl::toPose3(drl::makePose2(6.0, 2.5, 0.4));
  const auto jump = v.validate(c, reg, map, source, far_guess, far_guess);
  CHECK((jump.reasons & drl::kRejectCorrectionFromGuess));
  CHECK(jump.correction_translation == Approx(2.0));
  CHECK(jump.from_last_translation == Approx(2.0));

  // Only one half of the scan: inliers cover only part of the directions.
  std::vector<Eigen::Vector2f> half;
  for (const auto& p : source)
    if (p.x() > 0) half.push_back(p);
  const auto partial = v.validate(c, reg, map, half, reg.pose, std::nullopt);
  // DRL's definition: the fraction of all sectors (half the view: about half of them, 9 of
  // 16 with the sectors the half's edges touch), not of those holding points.
  CHECK(partial.inlier_angular_coverage == Approx(9.0 / 16.0));
  CHECK((partial.reasons & drl::kRejectInlierAngularCoverage));
  std::vector<Eigen::Vector2f> cluttered = half;
  for (int i = 0; i < 400; ++i)
    cluttered.emplace_back(-0.3f - 0.001f * i, 0.05f * (i % 7));  // fake obstacle behind
  const auto clutter = v.validate(
      drl::ValidationConfig{.min_inlier_ratio = 0.0, .max_outlier_angular_dominance = 0.1}, reg,
      map, cluttered, reg.pose, std::nullopt);
  CHECK(clutter.outlier_angular_dominance > 0.1);
  CHECK((clutter.reasons & drl::kRejectOutlierAngularDominance));
}

TEST_CASE("voxel grid and random sample") {
  std::vector<Eigen::Vector2f> in;
  for (int i = 0; i < 1000; ++i) in.emplace_back(0.001f * i, 0.0f);  // 1 m line, 1 mm apart
  in.emplace_back(std::nanf(""), 0.0f);
  drl::VoxelGrid<2> vg(0.1f);
  std::vector<Eigen::Vector2f> out;
  vg.filter(in, out);
  CHECK(out.size() == 10);
  CHECK(out[0].x() == Approx(0.0495f));
  drl::RandomSample rs(100, 7);
  std::vector<Eigen::Vector2f> a, b;
  rs.filter(in, a);
  drl::RandomSample rs2(100, 7);
  rs2.filter(in, b);
  REQUIRE(a.size() == 100);
  CHECK(a == b);
  for (std::size_t i = 1; i < a.size(); ++i)
    if (std::isfinite(a[i].x()) && std::isfinite(a[i - 1].x()))
      CHECK(a[i].x() > a[i - 1].x());  // order kept
}

}  // namespace test_registration_2d
