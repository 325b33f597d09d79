// Faults of a live input stream (the reliability issue's fault classes): a sensor that drops
// out for seconds, duplicated and out-of-order messages, and a clock that jumps back (a bag
// played again, a simulator restarted) or forward. The 3 DoF pipeline, synthetic scans with
// exact ground truth and exact odometry; every accepted pose is checked against the truth.
#include <catch2/catch.hpp>
#include <drl/pipeline/planar_localizer.hpp>

#include "planar_scene.hpp"
#include "test_support.hpp"

namespace test_input_faults {

namespace {

using Localizer = drl::PlanarLocalizer<drl::PointToLine, drl::PointToPoint>;

const drl::test::RoomWorld& world() { return drl::test::roomWorld(); }

// The robot drives a gentle arc through the room: 0.41 m/s, 2.9 deg/s.
drl::Pose2 truthAt(double t) { return drl::test::arcPose(t); }

double error(const drl::Pose3& p, double t) {
  return (drl::toPose2(p).translation() - truthAt(t).translation()).norm();
}

Localizer makeLocalizer() {
  drl::PlanarPipelineConfig c;
  c = drl::test::withoutWallTimeLimits(c);  // results must not depend on load
  Localizer loc = drl::makePlanarLocalizer<Localizer>(world().grid, c);
  loc.setPose(drl::toPose3(truthAt(0.0)), 0.0);
  return loc;
}

/// One message: the scan and the odometry of the robot at data time `t`, stamped `stamp`
/// (a clock that jumped stamps the same motion differently).
struct Feed {
  Localizer loc = makeLocalizer();
  const drl::Pose3 odom0_inv = drl::toPose3(truthAt(0.0)).inverse();
  int accepted = 0, wrong = 0;

  drl::UpdateReport send(double t, double stamp, int seed) {
    const auto scan = drl::test::scanFrom(world().segs, truthAt(t), 720, 0.005, seed);
    const drl::UpdateReport r = loc.update(scan, odom0_inv * drl::toPose3(truthAt(t)), stamp);
    REQUIRE(drl::isFinite(r.pose));
    if (r.accepted()) {
      ++accepted;
      wrong += error(r.pose, t) > 0.05;
    }
    return r;
  }
  drl::UpdateReport send(double t, int seed) { return send(t, t, seed); }
};

}  // namespace

TEST_CASE("a laser that drops out for 5 s while the odometry runs: tracked at the next scan") {
  Feed f;
  for (int k = 1; k <= 8; ++k) REQUIRE(f.send(k / 8.0, k).accepted());
  // No scans from 1 s to 6 s: the robot drove 2.1 m. The odometry delta is longer than
  // max_odometry_translation (1 m per update) but at the robot's speed, so it is believed.
  const drl::UpdateReport r = f.send(6.0, 100);
  CHECK_FALSE((r.input_flags & drl::kInputOdometryJump));
  CHECK(r.status == drl::Status::Tracking);
  CHECK(error(r.pose, 6.0) < 0.03);
  for (int k = 1; k <= 8; ++k) CHECK(f.send(6.0 + k / 8.0, 100 + k).accepted());
  CHECK(f.wrong == 0);
}

TEST_CASE("an odometry that jumps within one scan period is still not believed") {
  Feed f;
  for (int k = 1; k <= 8; ++k) REQUIRE(f.send(k / 8.0, k).accepted());
  // The odometry (not the robot) jumps 2 m in 0.125 s, 16 m/s: its delta is dropped.
  const drl::Pose3 jump = drl::toPose3(drl::makePose2(2.0, 0.0, 0.0));
  const double t = 9.0 / 8.0;
  const auto scan = drl::test::scanFrom(world().segs, truthAt(t), 720, 0.005, 9);
  const drl::UpdateReport r = f.loc.update(scan, jump * f.odom0_inv * drl::toPose3(truthAt(t)), t);
  CHECK((r.input_flags & drl::kInputOdometryJump));
  CHECK(r.accepted());
  CHECK(error(r.pose, t) < 0.03);
}

TEST_CASE("duplicated messages: the second copy gives the same pose") {
  Feed f;
  for (int k = 1; k <= 16; ++k) {
    const drl::UpdateReport first = f.send(k / 8.0, k);
    const drl::UpdateReport copy = f.send(k / 8.0, k);
    CHECK(first.accepted());
    CHECK(copy.accepted());
    CHECK((copy.pose.translation() - first.pose.translation()).norm() < 1e-3);
  }
  CHECK(f.accepted == 32);
  CHECK(f.wrong == 0);
}

TEST_CASE("out-of-order messages: a late one is ignored, the others tracked") {
  Feed f;
  int ignored = 0;
  for (int k = 1; k <= 24; k += 2) {
    // Scan k + 1 arrives before scan k.
    CHECK(f.send((k + 1) / 8.0, k + 1).accepted());
    const drl::Pose3 before = *f.loc.pose();
    const drl::UpdateReport late = f.send(k / 8.0, k);
    CHECK((late.input_flags & drl::kInputTimeWentBackwards));
    CHECK_FALSE(late.accepted());
    CHECK(f.loc.pose()->isApprox(before));
    ignored += !late.accepted();
  }
  CHECK(ignored == 12);
  CHECK_FALSE(f.loc.lost());
  CHECK(f.wrong == 0);
}

TEST_CASE("a clock reset (a bag played again): tracking goes on in the new timeline") {
  Feed f;
  // Stamps of a recording at 1000 s...
  f.loc.setPose(drl::toPose3(truthAt(0.0)), 1000.0);
  for (int k = 1; k <= 16; ++k) REQUIRE(f.send(k / 8.0, 1000.0 + k / 8.0, k).accepted());
  // ... then the clock restarts near 0 while the robot drives on. Before, every later update
  // was ignored as "time went backwards" until the clock reached 1002 s again.
  const drl::UpdateReport r = f.send(17 / 8.0, 0.5, 17);
  CHECK((r.input_flags & drl::kInputClockReset));
  CHECK_FALSE((r.input_flags & drl::kInputTimeWentBackwards));
  CHECK(r.accepted());
  for (int k = 18; k <= 32; ++k) CHECK(f.send(k / 8.0, 0.5 + (k - 17) / 8.0, k).accepted());
  CHECK(f.accepted == 32);
  CHECK(f.wrong == 0);
  CHECK_FALSE(f.loc.lost());
}

TEST_CASE("a clock that jumps forward by an hour: tracking goes on") {
  Feed f;
  for (int k = 1; k <= 8; ++k) REQUIRE(f.send(k / 8.0, k).accepted());
  for (int k = 9; k <= 16; ++k) CHECK(f.send(k / 8.0, 3600.0 + k / 8.0, k).accepted());
  CHECK(f.accepted == 16);
  CHECK(f.wrong == 0);
}

}  // namespace test_input_faults
