// The Localizer's steady state, 3 DoF and 6 DoF: once warmed up, an update allocates nothing
// (every buffer has reached its size), and a long run keeps its memory flat. The counted runs
// are ctest cases; the soak (2 hours of data at 10 Hz in each dimension) is hidden from ctest
// and run by scripts/soak.sh.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cstdio>
#include <cstdlib>
#include <drl/pipeline/planar_localizer.hpp>
#include <drl/pipeline/spatial_localizer.hpp>
#include <fstream>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "allocation_counter.hpp"
#include "planar_scene.hpp"
#include "spatial_room.hpp"
#include "test_support.hpp"

namespace test_steady_state {

namespace {

/// Resident set size of this process (bytes), from /proc/self/statm.
double residentBytes() {
  std::ifstream statm("/proc/self/statm");
  long pages = 0, resident = 0;
  statm >> pages >> resident;
  return static_cast<double>(resident) * static_cast<double>(sysconf(_SC_PAGESIZE));
}

/// What a run measured: updates, accepted, the largest error, allocations inside update()
/// after the warm-up, and the resident memory after the first minute and at the end.
struct SteadyRun {
  long updates = 0, accepted = 0, allocations = 0;
  double worst_error = 0.0;
  double rss_after_first_minute = 0.0, rss_at_end = 0.0;
};

constexpr double kRate = 10.0;  // Hz
// Updates before counting: every buffer reaches the size of the largest input of the run
// (the 3 DoF scans repeat their widths every 37 updates).
constexpr long kWarmUp = 40;

// ---- 3 DoF: the robot circles in the test room, 720-beam scans with 5 mm noise ----

using PlanarLoc = drl::PlanarLocalizer<drl::PointToLine, drl::PointToPoint>;

drl::Pose2 planarTruth(double t) {
  const double w = 2.0 * std::numbers::pi / 40.0;  // one lap in 40 s
  return drl::makePose2(4.0 + 1.5 * std::cos(w * t), 3.0 + 1.2 * std::sin(w * t),
                        w * t + std::numbers::pi / 2.0);
}

SteadyRun runPlanar(long updates) {
  const std::vector<drl::test::Segment> segs = drl::test::roomSegments();
  drl::PlanarPipelineConfig c;
  c = drl::test::withoutWallTimeLimits(c);  // results must not depend on load
  PlanarLoc loc = drl::makePlanarLocalizer<PlanarLoc>(drl::test::rasterize(segs), c);
  loc.setPose(drl::toPose3(planarTruth(0.0)), 0.0);
  const drl::Pose3 odom0_inv = drl::toPose3(planarTruth(0.0)).inverse();
  SteadyRun run;
  for (long k = 1; k <= updates; ++k) {
    const double t = static_cast<double>(k) / kRate;
    auto scan = drl::test::scanFrom(segs, planarTruth(t), 720, 0.005, static_cast<unsigned>(k));
    // A sector without returns of a varying width (0 - 36 beams): the input size changes from
    // scan to scan, as a real laser's valid beams do.
    scan.resize(scan.size() - static_cast<std::size_t>(k % 37));
    const drl::Pose3 odometry = odom0_inv * drl::toPose3(planarTruth(t));
    drl::UpdateReport r;
    if (k > kWarmUp) {
      drl::test::AllocationCount count;
      r = loc.update(scan, odometry, t);
      run.allocations += count.allocations();
    } else {
      r = loc.update(scan, odometry, t);
    }
    ++run.updates;
    if (r.accepted()) {
      ++run.accepted;
      run.worst_error =
          std::max(run.worst_error,
                   (drl::toPose2(r.pose).translation() - planarTruth(t).translation()).norm());
    }
    if (k == static_cast<long>(60 * kRate)) run.rss_after_first_minute = residentBytes();
  }
  run.rss_at_end = residentBytes();
  return run;
}

// ---- 6 DoF: a sensor flies a loop in a closed 4 x 3 x 2.5 m room ----

using SpatialLoc = drl::SpatialLocalizer<>;

drl::Pose3 spatialTruth(double t) {
  const double w = 2.0 * std::numbers::pi / 40.0;
  return drl::makePose3(2.0 + 0.6 * std::cos(w * t), 1.5 + 0.5 * std::sin(w * t),
                        1.2 + 0.1 * std::sin(2.0 * w * t), 0.05 * std::sin(w * t),
                        0.04 * std::cos(w * t), w * t);
}

SteadyRun runSpatial(long updates) {
  const drl::PointCloud map = drl::test::closedRoomCloud(0.0f);  // exact surfaces
  drl::SpatialPipelineConfig c;
  c.map.search_resolution = 0.04f;
  c = drl::test::withoutWallTimeLimits(c);  // results must not depend on load
  SpatialLoc loc = drl::makeSpatialLocalizer<SpatialLoc>(map, c);
  loc.setPose(spatialTruth(0.0), 0.0);
  std::mt19937 rng(3);
  std::normal_distribution<float> noise(0.0f, 0.003f);
  std::vector<Eigen::Vector3f> cloud;
  cloud.reserve(map.points.size());
  SteadyRun run;
  for (long k = 1; k <= updates; ++k) {
    const double t = static_cast<double>(k) / kRate;
    const drl::Pose3 truth = spatialTruth(t);
    const Eigen::Matrix3f R = truth.linear().transpose().cast<float>();
    const Eigen::Vector3f o = truth.translation().cast<float>();
    cloud.clear();  // every third map point seen from the sensor, with 3 mm noise
    for (std::size_t i = static_cast<std::size_t>(k) % 3; i < map.points.size(); i += 3)
      cloud.push_back(R * (map.points[i] - o) +
                      Eigen::Vector3f(noise(rng), noise(rng), noise(rng)));
    drl::UpdateReport r;
    if (k > kWarmUp) {
      drl::test::AllocationCount count;
      r = loc.update(cloud, drl::Pose3::Identity(), t);
      run.allocations += count.allocations();
    } else {
      r = loc.update(cloud, drl::Pose3::Identity(), t);
    }
    ++run.updates;
    if (r.accepted()) {
      ++run.accepted;
      run.worst_error =
          std::max(run.worst_error, (r.pose.translation() - truth.translation()).norm());
    }
    if (k == static_cast<long>(60 * kRate)) run.rss_after_first_minute = residentBytes();
  }
  run.rss_at_end = residentBytes();
  return run;
}

void report(const char* name, const SteadyRun& r) {
  WARN(name << ": " << r.accepted << " / " << r.updates << " accepted, worst error "
            << r.worst_error * 1e3 << " mm, " << r.allocations << " allocations after " << kWarmUp
            << " updates; RSS " << r.rss_after_first_minute / 1048576.0
            << " MiB after the first minute, " << r.rss_at_end / 1048576.0 << " MiB at the end");
}

void checkSteady(const SteadyRun& r) {
  CHECK(r.accepted == r.updates);
  CHECK(r.worst_error < 0.02);
  CHECK(r.allocations == 0);
}

/// Updates of the soak: DRL_SOAK_SECONDS of data (default 2 hours) at 10 Hz.
long soakUpdates() {
  const char* s = std::getenv("DRL_SOAK_SECONDS");
  const double seconds = s ? std::atof(s) : 7200.0;
  return static_cast<long>(std::max(seconds, 61.0) * kRate);
}

}  // namespace

TEST_CASE("steady state, 3 DoF: an update allocates nothing once warmed up") {
  const SteadyRun r = runPlanar(kWarmUp + 100);
  report("3 DoF", r);
  checkSteady(r);
}

TEST_CASE("steady state, 6 DoF: an update allocates nothing once warmed up") {
  const SteadyRun r = runSpatial(kWarmUp + 20);
  report("6 DoF", r);
  checkSteady(r);
}

// Hidden from ctest ([.]): scripts/soak.sh runs them in the Release build.
TEST_CASE("soak, 3 DoF: 2 hours at 10 Hz, memory flat, no allocation", "[.][soak]") {
  const SteadyRun r = runPlanar(soakUpdates());
  report("3 DoF soak", r);
  checkSteady(r);
  CHECK(r.rss_at_end - r.rss_after_first_minute <= 1048576.0);
}

TEST_CASE("soak, 6 DoF: 2 hours at 10 Hz, memory flat, no allocation", "[.][soak]") {
  const SteadyRun r = runSpatial(soakUpdates());
  report("6 DoF soak", r);
  checkSteady(r);
  CHECK(r.rss_at_end - r.rss_after_first_minute <= 1048576.0);
}

}  // namespace test_steady_state
