// The 3 DoF pipeline on synthetic scans with known ground truth: convergence from a wrong
// initial pose, occlusion, clutter, odometry jumps and bad input.
#include <catch2/catch.hpp>
#include <drl/pipeline/planar_localizer.hpp>

#include "planar_scene.hpp"
#include "test_support.hpp"

namespace test_localizer {

namespace {

using Localizer = drl::PlanarLocalizer<drl::PointToLine, drl::PointToPoint>;

const drl::test::RoomWorld& world() { return drl::test::roomWorld(); }

// Robot pose along a gentle arc inside the room at time t.
drl::Pose2 truthAt(double t) { return drl::test::arcPose(t); }

double err(const drl::Pose3& p, const drl::Pose2& truth) {
  return (drl::toPose2(p).translation() - truth.translation()).norm();
}

// Default parameters, but no wall-time limits: results must not depend on the machine's load
// (sanitizer builds on a busy CI machine run many times slower).
drl::PlanarPipelineConfig untimedConfig() {
  drl::PlanarPipelineConfig c;
  c = drl::test::withoutWallTimeLimits(c);  // results must not depend on load
  return c;
}

Localizer makeLocalizer() {
  return drl::makePlanarLocalizer<Localizer>(world().grid, untimedConfig());
}

}  // namespace

TEST_CASE("initial pose off by 0.3 m and 10 degrees converges within 5 updates") {
  Localizer loc = makeLocalizer();
  const drl::Pose2 start = truthAt(0.0);
  loc.setPose(drl::toPose3(drl::makePose2(start.translation().x() + 0.3 * std::cos(0.7),
                                          start.translation().y() + 0.3 * std::sin(0.7),
                                          drl::yawOf(start) + drl::radians(10.0))),
              0.0);
  // Odometry: exact relative motion from the truth (identity at t = 0).
  const drl::Pose3 odom0_inv = drl::toPose3(start).inverse();
  int first_good = -1;
  for (int k = 0; k < 5; ++k) {
    const double t = 0.125 * k;
    const auto scan = drl::test::scanFrom(world().segs, truthAt(t), 1440, 0.005, k + 1);
    const auto r = loc.update(scan, odom0_inv * drl::toPose3(truthAt(t)), t);
    INFO("update " << k << " status " << drl::toString(r.status) << " error "
                   << err(r.pose, truthAt(t)));
    CHECK(drl::isFinite(r.pose));
    if (r.accepted() && err(r.pose, truthAt(t)) < 0.05 && first_good < 0) first_good = k;
  }
  CHECK(first_good >= 0);
  CHECK(loc.pose().has_value());
  CHECK(err(*loc.pose(), truthAt(0.5)) < 0.05);
}

TEST_CASE("tracking along a path: occlusion and clutter") {
  Localizer loc = makeLocalizer();
  loc.setPose(drl::toPose3(truthAt(0.0)), 0.0);
  const drl::Pose3 odom0_inv = drl::toPose3(truthAt(0.0)).inverse();
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  double worst_blocked = 0.0;
  int tracked_cluttered = 0, cluttered_updates = 0;
  for (int k = 1; k <= 40; ++k) {
    const double t = 0.125 * k;
    auto scan = drl::test::scanFrom(world().segs, truthAt(t), 1440, 0.005, k);
    const bool blocked = k > 10 && k <= 25;  // a 90-degree sector of beams blocked
    const bool clutter = k > 25;             // 30 % of the points replaced by fake obstacles
    if (blocked) {
      std::erase_if(scan, [](const Eigen::Vector3f& p) {
        const double a = std::atan2(p.y(), p.x());
        return a > 0.0 && a < std::numbers::pi / 2;
      });
    }
    if (clutter) {
      for (std::size_t i = 0; i < scan.size(); ++i) {
        if (i % 10 < 3) {
          // A point 0.3-1.3 m from the robot: people and boxes that are not in the map.
          const float r = 0.8f + 0.5f * u(rng), a = 3.14159f * u(rng);
          scan[i] = Eigen::Vector3f(r * std::cos(a), r * std::sin(a), 0.0f);
        }
      }
    }
    const auto r = loc.update(scan, odom0_inv * drl::toPose3(truthAt(t)), t);
    INFO("update " << k << " status " << drl::toString(r.status) << " reasons "
                   << drl::rejectReasonsToString(r.validation.reasons));
    if (blocked) {
      REQUIRE(r.accepted());
      worst_blocked = std::max(worst_blocked, err(r.pose, truthAt(t)));
    }
    if (clutter) {
      ++cluttered_updates;
      tracked_cluttered += r.status == drl::Status::Tracking;
      CHECK(err(r.pose, truthAt(t)) < 0.02);
    }
  }
  CHECK(worst_blocked <= 0.020);
  CHECK(tracked_cluttered == cluttered_updates);
}

TEST_CASE("a 1 m odometry jump is recovered") {
  Localizer loc = makeLocalizer();
  loc.config.escalation.max_odometry_translation =
      5.0;  // believe the jump, so recovery must fix it
  loc.setPose(drl::toPose3(truthAt(0.0)), 0.0);
  const drl::Pose3 odom0_inv = drl::toPose3(truthAt(0.0)).inverse();
  const drl::Pose3 jump = drl::toPose3(drl::makePose2(1.0, 0.0, 0.0));
  bool recovered = false;
  for (int k = 1; k <= 12; ++k) {
    const double t = 0.125 * k;
    drl::Pose3 odom = odom0_inv * drl::toPose3(truthAt(t));
    if (k >= 4) odom = jump * odom;  // wheel slip: odometry jumps 1 m forward in its frame
    const auto scan = drl::test::scanFrom(world().segs, truthAt(t), 1440, 0.005, k);
    const auto r = loc.update(scan, odom, t);
    INFO("update " << k << " status " << drl::toString(r.status) << " tracking reasons "
                   << drl::rejectReasonsToString(r.tracking_validation.reasons) << " final reasons "
                   << drl::rejectReasonsToString(r.validation.reasons) << " inliers "
                   << r.validation.inlier_ratio << " correction "
                   << r.validation.correction_translation);
    if (k == 4) {
      CHECK(r.status == drl::Status::Recovered);
      recovered = r.status == drl::Status::Recovered;
    }
    if (k >= 4 && r.accepted()) CHECK(err(r.pose, truthAt(t)) < 0.03);
  }
  CHECK(recovered);
  CHECK(err(*loc.pose(), truthAt(1.5)) < 0.03);
}

TEST_CASE("with jump detection an implausible odometry delta is ignored") {
  Localizer loc = makeLocalizer();
  loc.config.escalation.max_odometry_translation = 0.5;
  loc.setPose(drl::toPose3(truthAt(0.0)), 0.0);
  const drl::Pose3 odom0_inv = drl::toPose3(truthAt(0.0)).inverse();
  const drl::Pose3 jump = drl::toPose3(drl::makePose2(1.0, 0.0, 0.0));
  auto r = loc.update(drl::test::scanFrom(world().segs, truthAt(0.0), 1440, 0.005, 2),
                      odom0_inv * drl::toPose3(truthAt(0.0)), 0.0);
  REQUIRE(r.accepted());
  r = loc.update(drl::test::scanFrom(world().segs, truthAt(0.125), 1440, 0.005, 3),
                 jump * odom0_inv * drl::toPose3(truthAt(0.125)), 0.125);
  CHECK((r.input_flags & drl::kInputOdometryJump));
  CHECK(r.accepted());
  CHECK(err(r.pose, truthAt(0.125)) < 0.03);
}

TEST_CASE("bad input is rejected without changing the pose") {
  Localizer loc = makeLocalizer();
  const drl::Pose3 start = drl::toPose3(truthAt(0.0));
  loc.setPose(start, 1.0);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();

  SECTION("all-invalid scan") {
    std::vector<Eigen::Vector3f> invalid(1440, Eigen::Vector3f(nan, inf, 0.0f));
    const auto r = loc.update(invalid, drl::Pose3::Identity(), 1.1);
    CHECK(r.status == drl::Status::Rejected);
    CHECK((r.input_flags & drl::kInputEmptyCloud));
    CHECK(drl::isFinite(r.pose));
    CHECK(r.pose.isApprox(start));
    CHECK(loc.pose()->isApprox(start));
  }
  SECTION("empty scan") {
    const auto r = loc.update(std::vector<Eigen::Vector3f>{}, drl::Pose3::Identity(), 1.1);
    CHECK(r.status == drl::Status::Rejected);
    CHECK(r.pose.isApprox(start));
  }
  SECTION("time going backwards") {
    const auto scan = drl::test::scanFrom(world().segs, truthAt(0.0), 720);
    CHECK(loc.update(scan, drl::Pose3::Identity(), 1.2).accepted());
    const auto r = loc.update(scan, drl::Pose3::Identity(), 0.5);
    CHECK(r.status == drl::Status::Rejected);
    CHECK((r.input_flags & drl::kInputTimeWentBackwards));
  }
  SECTION("non-finite odometry and stamp") {
    const auto scan = drl::test::scanFrom(world().segs, truthAt(0.0), 720);
    drl::Pose3 bad = drl::Pose3::Identity();
    bad.translation().x() = std::nan("");
    auto r = loc.update(scan, bad, 1.1);
    CHECK((r.input_flags & drl::kInputNonFiniteOdometry));
    CHECK(drl::isFinite(r.pose));
    r = loc.update(scan, drl::Pose3::Identity(), std::nan(""));
    CHECK((r.input_flags & drl::kInputNonFiniteStamp));
    CHECK(drl::isFinite(r.pose));
  }
  SECTION("far-away clutter only: rejected, then lost after the failure limit") {
    loc.config.escalation.lost_after_failures = 3;
    std::vector<Eigen::Vector3f> junk;
    for (int i = 0; i < 300; ++i) junk.emplace_back(0.3f + 0.001f * i, 0.2f, 0.0f);
    drl::UpdateReport r;
    for (int k = 0; k < 3; ++k) r = loc.update(junk, drl::Pose3::Identity(), 1.1 + k);
    CHECK(r.status == drl::Status::Lost);
    CHECK(drl::isFinite(r.pose));
    // The map comes back into view: tracking resumes (no global stage: it keeps trying).
    const auto scan = drl::test::scanFrom(world().segs, truthAt(0.0), 1440);
    r = loc.update(scan, drl::Pose3::Identity(), 5.0);
    CHECK(r.accepted());
    CHECK_FALSE(loc.lost());
  }
}

TEST_CASE("no initial pose and no global stage: not initialized") {
  Localizer loc = makeLocalizer();
  const auto scan = drl::test::scanFrom(world().segs, truthAt(0.0), 720);
  const auto r = loc.update(scan, drl::Pose3::Identity(), 0.0);
  CHECK(r.status == drl::Status::NotInitialized);
  CHECK_FALSE(loc.hasPose());
}

}  // namespace test_localizer
