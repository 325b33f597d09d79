// SweepAssembler on a synthetic tilting laser: a Hokuyo-like scanner on a mount tilting about
// its y axis (triangle wave, as the ship_interior_corner robot's), carried by a robot driving
// an arc and pitching, inside a known box room. Every beam is ray-cast at its own time with the
// exact sensor pose, so an assembled point lies on the room's walls exactly when the assembler
// used the right transform for it.
#include <atomic>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <drl/sensors/sweep_assembler.hpp>
#include <new>

#include "allocation_counter.hpp"

namespace test_sweep_assembler {

namespace {

using drl::Pose3;

// The room: an axis-aligned box in the odom frame (floor at z = 0).
const Eigen::Vector3d kRoomMin(-3.0, -2.5, 0.0), kRoomMax(4.0, 3.5, 2.6);

double distanceToRoom(const Eigen::Vector3d& p) {
  double d = 1e9;
  for (int a = 0; a < 3; ++a)
    d = std::min({d, std::abs(p[a] - kRoomMin[a]), std::abs(p[a] - kRoomMax[a])});
  // A point outside the box is off the walls by at least its distance outside.
  for (int a = 0; a < 3; ++a) d = std::max({d, kRoomMin[a] - p[a], p[a] - kRoomMax[a]});
  return d;
}

// Range from o (inside) along unit d to the box.
double castRay(const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  double t = 1e9;
  for (int a = 0; a < 3; ++a) {
    if (d[a] > 1e-12) t = std::min(t, (kRoomMax[a] - o[a]) / d[a]);
    if (d[a] < -1e-12) t = std::min(t, (kRoomMin[a] - o[a]) / d[a]);
  }
  return t;
}

// Robot: 0.5 m/s on an arc (0.4 rad/s), pitching +-0.1 rad (a ramp), in odom.
Pose3 basePose(double t) {
  const double w = 0.4, v = 0.5, r = v / w;
  const double yaw = w * t;
  return drl::makePose3(r * std::sin(yaw), r * (1.0 - std::cos(yaw)), 0.05 * std::sin(t), 0.0,
                        0.1 * std::sin(1.3 * t), yaw);
}

// Tilt: triangle wave between -0.5 and 1.0 rad, 1 s per stroke, starting at -0.5 when t = 0.
constexpr double kTiltLow = -0.5, kTiltHigh = 1.0, kStroke = 1.0;
double tilt(double t) {
  const double phase = std::fmod(t, 2.0 * kStroke) / kStroke;  // [0, 2)
  const double s = phase < 1.0 ? phase : 2.0 - phase;
  return kTiltLow + (kTiltHigh - kTiltLow) * s;
}

const Pose3 kBaseToMount = drl::makePose3(0.468, 0.0, 0.243, 0, 0, 0);
const Pose3 kTiltToLaser = drl::makePose3(0.018, 0.04, 0.06, 0, 0, 0);
Pose3 mountToTilt(double t) { return drl::makePose3(0, 0, 0, 0, tilt(t), 0); }
Pose3 laserPose(double t) { return basePose(t) * kBaseToMount * mountToTilt(t) * kTiltToLaser; }

constexpr double kEnd = 8.0;  // s of transforms

drl::TransformBuffer makeTf() {
  drl::TransformBuffer tf;
  for (int k = 0; k * 0.01 <= kEnd + 1e-9; ++k)
    tf.add("odom", "base_footprint", k * 0.01, basePose(k * 0.01));
  // 25 Hz, so every stroke end (a multiple of 1 s) is a sample and the wave is exact in between.
  for (int k = 0; k * 0.04 <= kEnd + 1e-9; ++k) {
    tf.add("laser_tilt_mount_link", "laser_tilt_link", k * 0.04, mountToTilt(k * 0.04));
  }
  tf.setStatic("base_footprint", "laser_tilt_mount_link", kBaseToMount);
  tf.setStatic("laser_tilt_link", "laser", kTiltToLaser);
  return tf;
}

// A Hokuyo UTM-30LX-like scan (the ship robot's: 681 beams over +-119.5 deg, 66 ms sweep,
// 10 Hz), each beam cast with the laser pose at its own time.
drl::LaserScan makeScan(double stamp) {
  drl::LaserScan s;
  s.stamp = stamp;
  s.frame_id = "laser";
  s.angle_min = -2.08621383f;
  s.angle_increment = 0.00613592332f;
  s.angle_max = s.angle_min + 680 * s.angle_increment;
  s.time_increment = 9.76562515e-05f;
  s.scan_time = 0.1f;
  s.range_min = 0.02f;
  s.range_max = 30.0f;
  s.ranges.resize(681);
  for (std::size_t i = 0; i < s.ranges.size(); ++i) {
    const Pose3 m = laserPose(s.beamTime(i));
    const double a = static_cast<double>(s.angle_min) +
                     static_cast<double>(i) * static_cast<double>(s.angle_increment);
    const Eigen::Vector3d d = m.linear() * Eigen::Vector3d(std::cos(a), std::sin(a), 0.0);
    s.ranges[i] = static_cast<float>(castRay(m.translation(), d));
  }
  return s;
}

std::vector<drl::LaserScan> makeScans(double t0, double t1) {
  std::vector<drl::LaserScan> out;
  for (double t = t0; t + 0.1 < t1; t += 0.1) out.push_back(makeScan(t));
  return out;
}

struct Sweep {
  double reference = 0, start = 0, end = 0, tilt_min = 0, tilt_max = 0;
  std::size_t scans = 0, points = 0;
  double max_error = 0;  // largest distance of an assembled point to the room (m)
};

Sweep collect(const drl::SweepAssembler& a) {
  Sweep s{a.referenceTime(), a.startTime(), a.endTime(),      a.minTilt(),
          a.maxTilt(),       a.scans(),     a.cloud().size(), 0};
  const Pose3 odom_from_base = basePose(a.referenceTime());
  for (const Eigen::Vector3f& p : a.cloud().points) {
    s.max_error = std::max(s.max_error, distanceToRoom(odom_from_base * p.cast<double>()));
  }
  return s;
}

std::vector<Sweep> assemble(const drl::SweepAssemblyConfig& c,
                            const std::vector<drl::LaserScan>& scans,
                            const drl::TransformBuffer& tf) {
  drl::SweepAssembler a(c);
  std::vector<Sweep> out;
  for (const auto& s : scans) {
    if (a.add(s, tf)) out.push_back(collect(a));
  }
  return out;
}

drl::SweepAssemblyConfig config(drl::SweepMode mode = drl::SweepMode::HalfSweep) {
  drl::SweepAssemblyConfig c;
  c.scan.target_frame = "base_footprint";
  c.scan.fixed_frame = "odom";
  c.mode = mode;
  return c;
}

double worst(const std::vector<Sweep>& sweeps) {
  double w = 0;
  for (const auto& s : sweeps) w = std::max(w, s.max_error);
  return w;
}

}  // namespace

TEST_CASE("half sweeps: one cloud per tilt stroke, every point on the room's walls") {
  const drl::TransformBuffer tf = makeTf();
  const auto scans = makeScans(0.013, kEnd);
  const auto sweeps = assemble(config(), scans, tf);
  // Strokes end at 1, 2, ... 7 s; the first complete stroke is [1, 2].
  REQUIRE(sweeps.size() >= 6);
  for (std::size_t k = 0; k < sweeps.size(); ++k) {
    const Sweep& s = sweeps[k];
    INFO("sweep " << k << ": " << s.scans << " scans, " << s.points << " points, tilt ["
                  << s.tilt_min << ", " << s.tilt_max << "], max error " << s.max_error * 1000
                  << " mm");
    // A stroke boundary falls inside one scan; that scan goes to whichever side its motion
    // is, so a stroke holds 9 or 10 scans of the 10 in 1 s.
    if (k > 0) {
      CHECK(s.scans >= 9);
      CHECK(s.scans <= 11);
      CHECK(s.tilt_max - s.tilt_min > 0.8 * (kTiltHigh - kTiltLow));
    }
    CHECK(s.reference == Approx(s.end - 680 * 9.76562515e-05).margin(1e-9));  // last scan's stamp
    CHECK(s.points > 5000);
    // Float points and 5 ms de-skew knots: micrometres; 1 mm is a tight bound.
    CHECK(s.max_error < 1e-3);
  }
}

TEST_CASE("without de-skew or without motion compensation the sweep is deformed") {
  const drl::TransformBuffer tf = makeTf();
  const auto scans = makeScans(0.013, kEnd);
  const double good = worst(assemble(config(), scans, tf));

  auto no_deskew = config();
  no_deskew.scan.deskew = false;  // one sensor pose per scan, at its stamp
  const double bad_deskew = worst(assemble(no_deskew, scans, tf));

  auto no_motion = config();
  no_motion.compensate_motion = false;  // robot assumed still during the sweep
  const double bad_motion = worst(assemble(no_motion, scans, tf));

  INFO("max error: de-skewed " << good * 1000 << " mm, no per-beam de-skew " << bad_deskew * 1000
                               << " mm, no motion compensation " << bad_motion * 1000 << " mm");
  CHECK(good < 1e-3);
  // 66 ms per scan at 1.5 rad/s of tilt and 0.5 m/s: the last beams are several cm off.
  CHECK(bad_deskew > 0.03);
  // A 1 s stroke at 0.5 m/s and 0.4 rad/s: decimetres.
  CHECK(bad_motion > 0.2);
}

TEST_CASE("full sweeps and time windows") {
  const drl::TransformBuffer tf = makeTf();
  const auto scans = makeScans(0.013, kEnd);
  const auto full = assemble(config(drl::SweepMode::FullSweep), scans, tf);
  REQUIRE(full.size() >= 3);
  for (std::size_t k = 1; k < full.size(); ++k) {
    CHECK(full[k].scans >= 19);
    CHECK(full[k].scans <= 21);
    CHECK(full[k].max_error < 1e-3);
  }

  auto window = config(drl::SweepMode::TimeWindow);
  window.window = 0.45;
  window.reference = drl::SweepReference::MiddleScan;
  const auto windows = assemble(window, scans, tf);
  REQUIRE(windows.size() >= 10);
  for (const auto& w : windows) {
    CHECK(w.scans == 5);  // 4 x 0.1 s + one 66 ms scan >= 0.45 s
    CHECK(w.max_error < 1e-3);
    CHECK(w.reference > w.start);
    CHECK(w.reference < w.end);
  }
}

TEST_CASE("a stalled tilt mount still yields clouds when a window bounds the sweep") {
  drl::TransformBuffer tf;
  for (int k = 0; k <= 400; ++k) tf.add("odom", "base_footprint", k * 0.01, basePose(k * 0.01));
  tf.setStatic("base_footprint", "laser_tilt_mount_link", kBaseToMount);
  tf.setStatic("laser_tilt_mount_link", "laser_tilt_link", mountToTilt(0.0));
  tf.setStatic("laser_tilt_link", "laser", kTiltToLaser);
  auto c = config();
  c.window = 1.0;
  drl::SweepAssembler a(c);
  int completed = 0;
  for (int k = 0; k < 35; ++k) {
    drl::LaserScan s;
    s.stamp = 0.013 + 0.1 * k;
    s.frame_id = "laser";
    s.angle_min = -1.0f;
    s.angle_increment = 0.01f;
    s.time_increment = 1e-4f;
    s.range_min = 0.02f;
    s.range_max = 30.0f;
    s.ranges.assign(201, 2.0f);
    completed += a.add(s, tf);
  }
  CHECK(completed == 3);
  CHECK(a.scans() == 10);
}

TEST_CASE("the steady state does not allocate") {
  const drl::TransformBuffer tf = makeTf();
  const auto scans = makeScans(0.013, kEnd);
  drl::SweepAssembler a(config());
  std::size_t k = 0;
  int sweeps = 0;
  // Warm up over three strokes (every buffer reaches its largest size), then count.
  for (; k < scans.size() && sweeps < 3; ++k) sweeps += a.add(scans[k], tf);
  REQUIRE(sweeps == 3);
  long allocations = 0;
  {
    drl::test::AllocationCount count;
    for (; k < scans.size(); ++k) sweeps += a.add(scans[k], tf);
    allocations = count.allocations();
  }
  CHECK(sweeps >= 6);
  CHECK(allocations == 0);
}

TEST_CASE("bad input: missing transforms, time going backwards, bad configurations") {
  const drl::TransformBuffer tf = makeTf();
  drl::SweepAssembler a(config());
  for (const auto& s : makeScans(1.013, 1.5)) a.add(s, tf);
  const std::size_t pending = a.pendingScans();
  REQUIRE(pending > 0);
  // Beyond the recorded transforms: an error, and the pending sweep is unchanged.
  drl::LaserScan late = makeScan(1.6);
  late.stamp = kEnd + 1.0;
  CHECK_THROWS_AS(a.add(late, tf), drl::TransformError);
  CHECK(a.pendingScans() == pending);
  CHECK_THROWS_AS(a.add(makeScan(0.5), tf), drl::Error);  // before the last scan
  CHECK(a.pendingScans() == pending);
  drl::LaserScan nan_stamp = makeScan(1.6);
  nan_stamp.stamp = std::nan("");
  CHECK_THROWS_AS(a.add(nan_stamp, tf), drl::Error);
  // The assembler still works after the errors.
  a.add(makeScan(1.513), tf);
  CHECK(a.pendingScans() == pending + 1);
  CHECK(a.flush(tf));
  CHECK(a.scans() == pending + 1);
  CHECK_FALSE(a.flush(tf));

  auto w = config(drl::SweepMode::TimeWindow);
  CHECK_THROWS_AS(drl::SweepAssembler(w), drl::Error);  // no window
  auto no_frames = config();
  no_frames.tilt_child.clear();
  CHECK_THROWS_AS(drl::SweepAssembler(no_frames), drl::Error);
  auto zero_axis = config();
  zero_axis.tilt_axis.setZero();
  CHECK_THROWS_AS(drl::SweepAssembler(zero_axis), drl::Error);
}

}  // namespace test_sweep_assembler
