// Tests of the trajectory evaluation library (statistics, interpolation, corrections, time
// offsets, alignment), of the PNG writer (read back with libpng), of the plot inputs, and of
// the drl_evaluate tool end to end (its --plot where python3 has matplotlib).

#include <png.h>
#include <sys/wait.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <numbers>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "drl/core/occupancy_grid.hpp"
#include "drl/core/pose.hpp"
#include "drl/eval/covariance_csv.hpp"
#include "drl/eval/evaluation_plot.hpp"
#include "drl/eval/png_writer.hpp"
#include "drl/eval/pose_consistency.hpp"
#include "drl/eval/rigid_alignment.hpp"
#include "drl/eval/statistics.hpp"
#include "drl/eval/trajectory_evaluation.hpp"
#include "drl/io/map_server_writer.hpp"
#include "drl/pipeline/covariance.hpp"
#include "drl/replay/tum_trajectory.hpp"
#include "test_support.hpp"

namespace test_evaluation {

using drl::Pose3;
using drl::Trajectory;
using drl::eval::ErrorMode;
using drl::eval::EvaluationOptions;

namespace {

/// A figure-eight with varying speed: its shape pins down a rigid alignment and a time offset
/// (a circle at constant speed would not: a time shift there is just a rotation).
Pose3 lissajous(double t, bool with_3d = false) {
  const double s = t + 0.15 * std::sin(0.7 * t);  // non-uniform progress along the curve
  const double x = 3.0 * std::sin(0.5 * s);
  const double y = 1.5 * std::sin(1.0 * s);
  const double dx = 1.5 * std::cos(0.5 * s);
  const double dy = 1.5 * std::cos(1.0 * s);
  if (!with_3d) return drl::makePose3(x, y, 0.0, 0.0, 0.0, std::atan2(dy, dx));
  return drl::makePose3(x, y, 0.4 * std::sin(0.3 * s), 0.1 * std::sin(0.9 * s),
                        0.08 * std::cos(0.6 * s), std::atan2(dy, dx));
}

Trajectory sampled(double t0, double t1, double dt, const std::function<Pose3(double)>& f,
                   double stamp_shift = 0.0) {
  Trajectory out;
  // Stamps from the index, not by accumulation, so they land exactly where the tests expect.
  for (int i = 0; t0 + i * dt <= t1 + 1e-9; ++i) {
    const double t = t0 + i * dt;
    out.push_back({t + stamp_shift, f(t)});
  }
  return out;
}

double maxError(const drl::eval::EvaluationResult& r, bool rotation) {
  double m = 0.0;
  for (const auto& e : r.errors) m = std::max(m, rotation ? e.rotation : e.translation);
  return m;
}

std::uint32_t bigEndian(const std::vector<std::uint8_t>& d, std::size_t at) {
  return static_cast<std::uint32_t>(d[at]) << 24 | static_cast<std::uint32_t>(d[at + 1]) << 16 |
         static_cast<std::uint32_t>(d[at + 2]) << 8 | d[at + 3];
}

/// Width and height from a PNG file's IHDR chunk, after checking the signature and that IHDR
/// comes first (as the specification requires): the bytes as written, not libpng's reading.
std::pair<std::uint32_t, std::uint32_t> pngHeaderSize(const std::vector<std::uint8_t>& bytes) {
  REQUIRE(bytes.size() > 33);
  const std::vector<std::uint8_t> signature{0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  CHECK(std::equal(signature.begin(), signature.end(), bytes.begin()));
  CHECK(std::string(bytes.begin() + 12, bytes.begin() + 16) == "IHDR");
  return {bigEndian(bytes, 16), bigEndian(bytes, 20)};
}

/// A PNG file decoded by libpng, converted to `format` (PNG_FORMAT_RGB or PNG_FORMAT_GRAY);
/// `file_format` is the file's own format (PNG_FORMAT_FLAG_COLOR set for colour files).
struct DecodedPng {
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  std::uint32_t file_format = 0;
  std::vector<std::uint8_t> pixels;
};

DecodedPng decodePng(const std::string& path, std::uint32_t format) {
  png_image image;
  std::memset(&image, 0, sizeof image);
  image.version = PNG_IMAGE_VERSION;
  INFO(path);
  REQUIRE(png_image_begin_read_from_file(&image, path.c_str()) != 0);
  DecodedPng out;
  out.width = image.width;
  out.height = image.height;
  out.file_format = image.format;
  image.format = format;
  out.pixels.resize(PNG_IMAGE_SIZE(image));
  const bool ok = png_image_finish_read(&image, nullptr, out.pixels.data(), 0, nullptr) != 0;
  INFO((ok ? "" : image.message));
  REQUIRE(ok);
  return out;
}

std::vector<std::uint8_t> readBytes(const std::filesystem::path& path) {
  std::ifstream f(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

/// Single-quoted for the shell. Built by appending: GCC 12 reports a false -Wrestrict on
/// "literal" + std::string&& (GCC bug 105329).
std::string quote(const std::string& s) {
  std::string q = "'";
  q += s;
  q += "'";
  return q;
}

int runTool(const std::string& args) {
  const std::string tool = drl::test::toolsDir() + "/drl_evaluate";
  REQUIRE(std::filesystem::exists(tool));
  const int status = std::system((tool + " " + args).c_str());
  REQUIRE(WIFEXITED(status));
  return WEXITSTATUS(status);
}

}  // namespace

TEST_CASE("covariance: moved from the map origin to the base's position, then NEES") {
  // A registration whose information is about the map origin: sigma 1 cm for the
  // translation, 0.01 rad for the rotation, uncorrelated there; the base is 10 m out on x.
  drl::RegistrationResult r;
  r.rmse = 1.0;
  r.pose = drl::toPose3(drl::makePose2(10.0, 0.0, 0.3));
  r.information.setZero();
  r.information(0, 0) = r.information(1, 1) = 1e4;
  r.information(2, 2) = 1e4;
  const Eigen::Matrix<double, 6, 6> c = drl::poseCovariance<2>(r);
  // Turning the map by theta about the origin moves the base by 10 m * theta along y.
  CHECK(c(0, 0) == Approx(1e-4));
  CHECK(c(1, 1) == Approx(1e-4 + 100.0 * 1e-4));
  CHECK(c(1, 5) == Approx(10.0 * 1e-4));
  CHECK(c(5, 5) == Approx(1e-4));
  CHECK(c(0, 5) == Approx(0.0).margin(1e-15));
  CHECK(drl::poseCovariance<2>(r, 4.0)(5, 5) == Approx(4e-4));
  // A singular information (nothing observed) gives no covariance, never a made-up one.
  r.information.setZero();
  CHECK(drl::poseCovariance<2>(r).isZero());

  // NEES: an error of one sigma along one axis is 1, whatever the axis.
  const Eigen::Matrix<double, 6, 6> p = Eigen::Matrix<double, 6, 6>::Identity() * 1e-4;
  constexpr int kPlanar[3] = {0, 1, 5};
  constexpr int kAll[6] = {0, 1, 2, 3, 4, 5};
  const drl::Pose3 estimate = drl::makePose3(1.0, 2.0, 0.0, 0.0, 0.0, 0.5);
  CHECK(*drl::eval::nees(estimate, p, drl::makePose3(1.01, 2.0, 0.0, 0.0, 0.0, 0.5), kPlanar) ==
        Approx(1.0));
  CHECK(*drl::eval::nees(estimate, p, drl::makePose3(1.0, 2.0, 0.0, 0.0, 0.0, 0.51), kPlanar) ==
        Approx(1.0).epsilon(1e-6));
  CHECK(*drl::eval::nees(estimate, p, drl::makePose3(1.0, 2.0, 0.01, 0.01, 0.0, 0.5), kAll) ==
        Approx(2.0).epsilon(1e-3));
  CHECK_FALSE(drl::eval::nees(estimate, Eigen::Matrix<double, 6, 6>::Zero(), estimate, kPlanar));
  // The 95 % bounds of the mean over 100 planar estimates (chi-square, 300 degrees of freedom:
  // 253.9 and 349.9).
  drl::eval::NeesSummary s{.dimension = 3};
  for (int k = 0; k < 100; ++k) s.add(3.0);
  CHECK(s.lowerBound() == Approx(2.539).epsilon(2e-3));
  CHECK(s.upperBound() == Approx(3.499).epsilon(2e-3));
  CHECK(s.overconfidence() == Approx(1.0));
}

TEST_CASE("covariance CSV: drl_localize's diagnostics read back, bad rows named by line") {
  const std::string good = drl::test::writeScratchFile(
      "covariance_csv", "diag.csv",
      "stamp,status,cov_x_x,cov_x_y,cov_x_yaw,cov_y_y,cov_y_yaw,cov_yaw_yaw,map_updated\n"
      "1.5,tracking,4e-6,1e-6,0,9e-6,0,1e-8,0\n"
      "2.0,rejected,0,0,0,0,0,0,0\n");
  const auto rows = drl::eval::readCovarianceCsv(good);
  REQUIRE(rows.size() == 2);
  CHECK(rows[0].covariance(0, 1) == 1e-6);
  CHECK(rows[0].covariance(1, 0) == 1e-6);
  CHECK(rows[0].covariance(5, 5) == 1e-8);
  CHECK(drl::eval::covarianceAt(rows, 1.5) == &rows[0]);
  CHECK(drl::eval::covarianceAt(rows, 1.7) == nullptr);
  const std::string bad = drl::test::writeScratchFile("covariance_csv", "bad.csv",
                                                      "stamp,cov_x_x\n1.0,2e-6\n2.0,nan\n");
  CHECK_THROWS_WITH(drl::eval::readCovarianceCsv(bad),
                    Catch::Contains("bad.csv', line 3: column 'cov_x_x'"));
  const std::string short_row =
      drl::test::writeScratchFile("covariance_csv", "short.csv", "stamp,cov_x_x\n1.0\n");
  CHECK_THROWS_WITH(drl::eval::readCovarianceCsv(short_row), Catch::Contains("line 2: 1 fields"));
  const std::string none = drl::test::writeScratchFile("covariance_csv", "none.csv", "stamp,x\n");
  CHECK_THROWS_WITH(drl::eval::readCovarianceCsv(none), Catch::Contains("no stamp or no cov_*"));
}

TEST_CASE("statistics: mean, sample std, median, p95 (linear interpolation), max, rmse") {
  const auto s = drl::eval::statistics({4.0, 1.0, 3.0, 2.0});
  CHECK(s.count == 4);
  CHECK(s.mean == Approx(2.5));
  CHECK(s.std_dev == Approx(std::sqrt(5.0 / 3.0)));  // sample: sum of squares / (n - 1)
  CHECK(s.median == Approx(2.5));                    // even count: mean of the middle two
  CHECK(s.p95 == Approx(3.85));                      // position 0.95 * 3 = 2.85 -> 3 + 0.85
  CHECK(s.max == 4.0);
  CHECK(s.rmse == Approx(std::sqrt(30.0 / 4.0)));

  const auto odd = drl::eval::statistics({5.0, 1.0, 3.0});
  CHECK(odd.median == 3.0);
  CHECK(odd.p95 == Approx(4.8));

  const auto one = drl::eval::statistics({7.0});
  CHECK(one.mean == 7.0);
  CHECK(one.std_dev == 0.0);
  CHECK(one.median == 7.0);
  CHECK(one.p95 == 7.0);

  const auto none = drl::eval::statistics({});
  CHECK(none.count == 0);
  CHECK(std::isnan(none.mean));
  CHECK(std::isnan(none.std_dev));
  CHECK(std::isnan(none.median));
  CHECK(std::isnan(none.max));
}

TEST_CASE("ground-truth interpolation: exact stamps, in between, outside, gaps") {
  Trajectory gt{{0.0, drl::makePose3(0, 0, 0, 0, 0, 0.0)},
                {1.0, drl::makePose3(1, 0, 0, 0, 0, 0.2)},
                {2.0, drl::makePose3(3, 2, 0, 0, 0, 0.4)},
                {4.0, drl::makePose3(3, 2, 1, 0, 0, 0.4)}};
  const auto at1 = drl::eval::interpolateAt(gt, 1.0, 0.5);
  REQUIRE(at1);
  CHECK(at1->translation().x() == Approx(1.0));
  const auto mid = drl::eval::interpolateAt(gt, 1.5, 1.5);
  REQUIRE(mid);
  CHECK(mid->translation().x() == Approx(2.0));
  CHECK(mid->translation().y() == Approx(1.0));
  CHECK(drl::yawOf(*mid) == Approx(0.3));  // slerp of a rotation about z: linear in yaw
  const auto quarter = drl::eval::interpolateAt(gt, 0.25, 1.5);
  REQUIRE(quarter);
  CHECK(quarter->translation().x() == Approx(0.25));
  CHECK(drl::yawOf(*quarter) == Approx(0.05));

  // Outside the span: not scored.
  CHECK_FALSE(drl::eval::interpolateAt(gt, -0.01, 10.0));
  CHECK_FALSE(drl::eval::interpolateAt(gt, 4.01, 10.0));
  CHECK(drl::eval::lookupAt(gt, 4.01, 10.0).status == drl::eval::LookupStatus::OutsideSpan);
  // The last sample itself is inside.
  CHECK(drl::eval::interpolateAt(gt, 4.0, 0.5));

  // Gap rule: 2 s between the samples at 2 and 4.
  CHECK_FALSE(drl::eval::interpolateAt(gt, 3.0, 0.5));
  CHECK(drl::eval::lookupAt(gt, 3.0, 0.5).status == drl::eval::LookupStatus::GapTooLarge);
  CHECK(drl::eval::lookupAt(gt, 1.5, 0.5).status == drl::eval::LookupStatus::GapTooLarge);
  const auto across = drl::eval::interpolateAt(gt, 3.0, 2.0);
  REQUIRE(across);
  CHECK(across->translation().z() == Approx(0.5));
}

TEST_CASE("a trajectory against itself has zero error, constant offsets come out exactly") {
  const Trajectory est = sampled(0.0, 20.0, 0.125, [](double t) { return lissajous(t); });
  const Trajectory gt = sampled(0.0, 20.0, 0.01, [](double t) { return lissajous(t); });
  EvaluationOptions o;
  const auto self = drl::eval::evaluate(est, est, o);
  CHECK(self.scored == est.size());
  CHECK(self.translation.max == Approx(0.0).margin(1e-12));
  CHECK(self.rotation.max == Approx(0.0).margin(1e-9));

  // A body-frame offset of (6, 8) mm = 10 mm and 1 degree on every estimate.
  Trajectory off = est;
  const Pose3 delta = drl::makePose3(0.006, 0.008, 0.0, 0.0, 0.0, drl::radians(1.0));
  for (auto& p : off) p.pose = p.pose * delta;
  const auto r = drl::eval::evaluate(off, est, o);
  CHECK(r.scored == est.size());
  CHECK(r.translation.mean == Approx(0.010).epsilon(1e-9));
  CHECK(r.translation.std_dev == Approx(0.0).margin(1e-9));
  CHECK(drl::degrees(r.rotation.mean) == Approx(1.0).epsilon(1e-9));
  CHECK(drl::degrees(r.rotation.max) == Approx(1.0).epsilon(1e-9));

  // Against a densely sampled ground truth the interpolation error stays tiny.
  const auto dense = drl::eval::evaluate(est, gt, o);
  CHECK(dense.scored == est.size());
  CHECK(dense.translation.max < 1e-4);
  CHECK(dense.rotation.max < drl::radians(0.05));
}

TEST_CASE("ground-truth correction: pose_in_map = T_corr^-1 * pose_gt") {
  const Trajectory est = sampled(0.0, 10.0, 0.1, [](double t) { return lissajous(t); });
  const Pose3 t_corr =
      drl::makePose3(-14.51151285146342, -3.732753388857713, 0.0, 0.0, 0.0, 0.02680906954013);
  Trajectory gt = est;  // ground truth expressed in the frame where T_corr^-1 * gt = est
  for (auto& p : gt) p.pose = t_corr * p.pose;

  EvaluationOptions o;
  o.gt_correction = t_corr;
  const auto r = drl::eval::evaluate(est, gt, o);
  CHECK(r.translation.max == Approx(0.0).margin(1e-9));
  CHECK(r.rotation.max == Approx(0.0).margin(1e-9));

  // The opposite convention would be far off.
  o.gt_correction = t_corr.inverse();
  CHECK(drl::eval::evaluate(est, gt, o).translation.mean > 1.0);

  CHECK(drl::eval::parsePose("-14.5 -3.7 0.0268")
            .isApprox(drl::makePose3(-14.5, -3.7, 0, 0, 0, 0.0268)));
  CHECK(drl::eval::parsePose("1, 2, 3, 0.1, 0.2, 0.3")
            .isApprox(drl::makePose3(1, 2, 3, 0.1, 0.2, 0.3)));
  CHECK_THROWS_AS(drl::eval::parsePose("1 2"), drl::Error);
  CHECK_THROWS_AS(drl::eval::parsePose("1 2 x"), drl::Error);
}

TEST_CASE("ground-truth time offset: compare t with the ground truth at t + S") {
  const Trajectory est = sampled(0.0, 20.0, 0.125, [](double t) { return lissajous(t); });
  // The ground-truth pose stamped tau is the true pose at tau + 0.135 (Jarvis: S = -0.135).
  const Trajectory gt = sampled(
      0.0, 20.0, 0.01, [](double t) { return lissajous(t); }, -0.135);
  EvaluationOptions o;
  const auto without = drl::eval::evaluate(est, gt, o);
  CHECK(without.translation.mean > 0.05);  // ~0.135 s at 0.5-1.5 m/s

  o.gt_time_offset = -0.135;
  const auto with = drl::eval::evaluate(est, gt, o);
  CHECK(with.translation.max < 1e-4);
  CHECK(with.rotation.max < drl::radians(0.05));
  CHECK(with.time_offset == -0.135);
  // Without the offset the last two estimates (19.875 and 20 s) lie past the ground truth's
  // end at 19.865 s: counted, not scored.
  CHECK(with.estimates == est.size());
  CHECK(with.outside_span == 0);
  CHECK(without.outside_span == 2);
}

TEST_CASE("estimates outside the ground-truth span or in gaps are counted, not scored") {
  const Trajectory est = sampled(0.0, 10.0, 0.5, [](double t) { return lissajous(t); });
  Trajectory gt;
  for (const auto& p : sampled(2.0, 8.0, 0.1, [](double t) { return lissajous(t); })) {
    if (p.stamp < 4.25 || p.stamp > 5.75) gt.push_back(p);  // a dropout from 4.2 to 5.8 s
  }
  EvaluationOptions o;
  o.sensor_updates = 25;
  const auto r = drl::eval::evaluate(est, gt, o);
  CHECK(r.estimates == 21);
  CHECK(r.outside_span == 8);   // 0 .. 1.5 and 8.5 .. 10
  CHECK(r.gap_too_large == 3);  // 4.5, 5, 5.5
  CHECK(r.scored == 10);
  CHECK(r.notScored() == 11);
  REQUIRE(r.coverage);
  CHECK(*r.coverage == Approx(21.0 / 25.0));  // every estimate counts, scored or not
  CHECK(r.translation.count == r.scored);

  o.max_gt_gap = 3.0;
  CHECK(drl::eval::evaluate(est, gt, o).gap_too_large == 0);
}

TEST_CASE("bad evaluation input raises drl::Error") {
  const Trajectory est = sampled(0.0, 5.0, 0.5, [](double t) { return lissajous(t); });
  const Trajectory late = sampled(100.0, 105.0, 0.5, [](double t) { return lissajous(t); });
  EvaluationOptions o;
  CHECK_THROWS_AS(drl::eval::evaluate({}, est, o), drl::Error);
  CHECK_THROWS_AS(drl::eval::evaluate(est, {}, o), drl::Error);
  CHECK_THROWS_WITH(drl::eval::evaluate(est, late, o),
                    Catch::Contains("no estimate overlaps the ground truth in time"));
  Trajectory still(10, {0.0, Pose3::Identity()});
  for (std::size_t i = 0; i < still.size(); ++i) still[i].stamp = static_cast<double>(i);
  o.align = true;
  CHECK_THROWS_AS(drl::eval::evaluate(still, still, o), drl::Error);
}

TEST_CASE("6 DoF mode: 3D distance and full rotation angle") {
  const Trajectory gt = sampled(0.0, 10.0, 0.1, [](double t) { return lissajous(t, true); });
  Trajectory est = gt;
  const Pose3 delta = drl::makePose3(0.0, 0.0, 0.02, drl::radians(2.0), 0.0, 0.0);
  for (auto& p : est) p.pose = p.pose * delta;

  EvaluationOptions o;
  o.mode = ErrorMode::Full6Dof;
  const auto r6 = drl::eval::evaluate(est, gt, o);
  CHECK(r6.translation.mean == Approx(0.02).epsilon(1e-9));
  CHECK(drl::degrees(r6.rotation.mean) == Approx(2.0).epsilon(1e-9));

  // The planar mode ignores roll and height (except as they leak into xy through the tilt).
  o.mode = ErrorMode::Planar3Dof;
  const auto r3 = drl::eval::evaluate(est, gt, o);
  CHECK(drl::degrees(r3.rotation.max) < 1e-9);
  CHECK(r3.translation.mean < 0.02 * std::sin(0.2) + 1e-9);
}

TEST_CASE("rigid alignment recovers a known transform (Umeyama without scale, SE(2))") {
  std::vector<Eigen::Vector3d> src;
  for (int i = 0; i < 50; ++i) src.push_back(lissajous(0.3 * i, true).translation());
  const Pose3 t = drl::makePose3(3.0, -2.0, 0.5, 0.3, -0.2, 1.2);
  std::vector<Eigen::Vector3d> dst;
  for (const auto& p : src) dst.push_back(t * p);
  CHECK(drl::eval::alignRigid3d(src, dst).isApprox(t, 1e-9));

  const Pose3 t2 = drl::makePose3(3.0, -2.0, 0.0, 0.0, 0.0, -2.5);
  dst.clear();
  for (const auto& p : src) dst.push_back(t2 * p);
  CHECK(drl::eval::alignRigidPlanar(src, dst).isApprox(t2, 1e-9));
}

namespace {

/// gt = T * est with the ground-truth sample stamped tau holding the pose of time tau - 0.2
/// (S = +0.2), evaluated with alignment and a time-offset search of +-0.5 s.
struct MovedAndShifted {
  Trajectory est;
  Trajectory gt;
  EvaluationOptions options;
  drl::eval::EvaluationResult result;
};

MovedAndShifted movedAndShifted(const Pose3& t, ErrorMode mode) {
  const bool with_3d = mode == ErrorMode::Full6Dof;
  MovedAndShifted c;
  c.est = sampled(0.0, 25.0, 0.125, [&](double s) { return lissajous(s, with_3d); });
  c.gt = sampled(
      -1.0, 26.0, 0.01, [&](double s) { return t * lissajous(s, with_3d); }, 0.2);
  c.options.mode = mode;
  c.options.align = true;
  c.options.search_time_offset = 0.5;
  c.result = drl::eval::evaluate(c.est, c.gt, c.options);
  const auto& r = c.result;
  CHECK(r.time_offset == Approx(0.2).margin(0.005));
  CHECK(r.translation.mean < 1e-3);
  CHECK(maxError(r, true) < drl::radians(0.1));
  CHECK(r.alignment.isApprox(t.inverse(), 1e-3));
  return c;
}

}  // namespace

TEST_CASE("alignment and time-offset search: gt = T * est, shifted by 0.2 s") {
  SECTION("3 DoF: planar transform") {
    auto c = movedAndShifted(drl::makePose3(-7.3, 4.1, 0.0, 0.0, 0.0, 2.2), ErrorMode::Planar3Dof);
    CHECK(c.result.scored == c.est.size());
    // Without the search the fixed (wrong) offset leaves a clear error.
    c.options.search_time_offset = 0.0;
    CHECK(drl::eval::evaluate(c.est, c.gt, c.options).translation.mean > 0.05);
  }
  SECTION("6 DoF: spatial transform") {
    movedAndShifted(drl::makePose3(1.5, -0.7, 2.0, 0.4, -0.3, 0.9), ErrorMode::Full6Dof);
  }
}

TEST_CASE("groundTruthInEstimateFrame applies correction, alignment and offset") {
  const Trajectory est = sampled(0.0, 5.0, 0.5, [](double t) { return lissajous(t); });
  const Pose3 t_corr = drl::makePose3(1, 2, 0, 0, 0, 0.5);
  Trajectory gt = est;
  for (auto& p : gt) {
    p.pose = t_corr * p.pose;
    p.stamp += 0.25;
  }
  EvaluationOptions o;
  o.gt_correction = t_corr;
  o.gt_time_offset = 0.25;
  const auto r = drl::eval::evaluate(est, gt, o);
  CHECK(r.translation.max < 1e-9);
  const Trajectory mapped = drl::eval::groundTruthInEstimateFrame(gt, o, r);
  REQUIRE(mapped.size() == est.size());
  CHECK(mapped[3].stamp == Approx(est[3].stamp));
  CHECK(mapped[3].pose.isApprox(est[3].pose, 1e-9));
}

TEST_CASE("PNG writer: libpng reads back every pixel, grey and RGB") {
  const auto dir = drl::test::scratchDir("png_writer");
  // Flat areas, a gradient and noise, odd sizes.
  const int w = 301;
  const int h = 117;
  std::vector<std::uint8_t> rgb(static_cast<std::size_t>(w) * h * 3);
  std::uint32_t state = 12345;
  for (std::size_t i = 0; i < rgb.size(); ++i) {
    state = state * 1664525U + 1013904223U;
    rgb[i] =
        i % 7 == 0 ? static_cast<std::uint8_t>(state >> 24) : static_cast<std::uint8_t>(i / 900);
  }
  const std::string rgb_file = (dir / "rgb.png").string();
  drl::eval::writePng(rgb_file, w, h, rgb);
  const DecodedPng a = decodePng(rgb_file, PNG_FORMAT_RGB);
  CHECK(a.width == 301);
  CHECK(a.height == 117);
  CHECK((a.file_format & PNG_FORMAT_FLAG_COLOR) != 0);
  CHECK(a.pixels == rgb);
  const auto [file_w, file_h] = pngHeaderSize(readBytes(rgb_file));
  CHECK(file_w == 301);
  CHECK(file_h == 117);

  std::vector<std::uint8_t> grey(static_cast<std::size_t>(w) * h);
  for (std::size_t i = 0; i < grey.size(); ++i) grey[i] = static_cast<std::uint8_t>(i * 31 % 256);
  const std::string grey_file = (dir / "grey.png").string();
  drl::eval::writePng(grey_file, w, h, grey, drl::eval::PngFormat::Gray);
  const DecodedPng g = decodePng(grey_file, PNG_FORMAT_GRAY);
  CHECK((g.file_format & PNG_FORMAT_FLAG_COLOR) == 0);
  CHECK(g.pixels == grey);

  // Flat colour, as in most of a figure, is compressed (deflate through zlib).
  const std::vector<std::uint8_t> flat(200 * 150 * 3, 200);
  const std::string flat_file = (dir / "flat.png").string();
  drl::eval::writePng(flat_file, 200, 150, flat);
  CHECK(readBytes(flat_file).size() < flat.size() / 4);
  CHECK(decodePng(flat_file, PNG_FORMAT_RGB).pixels == flat);
  std::filesystem::remove(flat_file);

  // Rewriting replaces the file whole; nothing but the two PNGs is left in the folder.
  drl::eval::writePng(rgb_file, 2, 1, {1, 2, 3, 4, 5, 6});
  CHECK(decodePng(rgb_file, PNG_FORMAT_RGB).pixels == std::vector<std::uint8_t>{1, 2, 3, 4, 5, 6});
  CHECK(std::distance(std::filesystem::directory_iterator(dir),
                      std::filesystem::directory_iterator()) == 2);
}

TEST_CASE("PNG writer: bad images and unwritable paths raise drl::Error naming the path") {
  using Catch::Contains;
  const auto dir = drl::test::scratchDir("png_writer_errors");
  const std::vector<std::uint8_t> big(200 * 150 * 3, 200);
  const std::string file = (dir / "x.png").string();
  CHECK_THROWS_WITH(drl::eval::writePng(file, 10, 10, big), Contains("x.png"));
  CHECK_THROWS_AS(drl::eval::writePng(file, 0, 10, {}), drl::Error);
  CHECK_THROWS_WITH(drl::eval::writePng(file, 200, 150, big, drl::eval::PngFormat::Gray),
                    Contains("does not match"));
  const std::string unwritable = (dir / "no_such_folder" / "plot.png").string();
  CHECK_THROWS_WITH(drl::eval::writePng(unwritable, 200, 150, big),
                    Contains(unwritable) && Contains("No such file or directory"));
  // A folder in the way of the rename: the error names the path and no temporary is left.
  std::filesystem::create_directories(dir / "taken.png" / "inside");
  CHECK_THROWS_WITH(drl::eval::writePng((dir / "taken.png").string(), 200, 150, big),
                    Contains("taken.png"));
  CHECK(std::distance(std::filesystem::directory_iterator(dir),
                      std::filesystem::directory_iterator()) == 1);
}

TEST_CASE("plot inputs: errors CSV and the occupancy grid as grey codes, top row first") {
  const auto dir = drl::test::scratchDir("plot_inputs");
  drl::OccupancyGrid g;
  g.resolution = 0.5;
  g.width = 3;
  g.height = 2;
  g.cells = {0,  100, -1,  // row j = 0 (bottom)
             55, 0,   0};  // row j = 1 (top)
  const std::string codes = (dir / "map.png").string();
  drl::eval::writeOccupancyCodesPng(codes, g);
  const DecodedPng m = decodePng(codes, PNG_FORMAT_GRAY);
  REQUIRE(m.width == 3);
  REQUIRE(m.height == 2);
  CHECK(m.pixels == std::vector<std::uint8_t>{55, 0, 0, 0, 100, 255});

  const Trajectory est = sampled(0.0, 2.0, 0.5, [](double t) { return lissajous(t); });
  const auto r = drl::eval::evaluate(est, est, EvaluationOptions{});
  const auto csv = dir / "errors.csv";
  drl::eval::writeErrorsCsv(csv.string(), r);
  const auto text = readBytes(csv);
  std::istringstream lines(std::string(text.begin(), text.end()));
  std::string header;
  std::getline(lines, header);
  CHECK(header == "t,trans_err_m,rot_err_deg,est_x,est_y,est_yaw_rad,gt_x,gt_y,gt_yaw_rad");
  std::string first;
  std::getline(lines, first);
  CHECK_THAT(first, Catch::StartsWith("0.000000000,0.000000000,0.000000000,"));
  int rows = 1;
  for (std::string line; std::getline(lines, line);) ++rows;
  CHECK(rows == 5);
}

namespace {

/// The figure-eight estimate and a ground truth lagging by 0.135 s in a frame T_corr away, as
/// TUM files in `dir`; the options that score them: --gt-correction and --gt-time-offset.
struct ToolInputs {
  std::string est_file;
  std::string gt_file;
  std::string options = " --gt-correction '-14.5 -3.7 0.0268' --gt-time-offset -0.135";
};

ToolInputs writeToolInputs(const std::filesystem::path& dir) {
  const Trajectory est = sampled(0.0, 20.0, 0.125, [](double t) { return lissajous(t); });
  Trajectory gt = sampled(
      -1.0, 21.0, 0.01, [](double t) { return lissajous(t); }, -0.135);
  const Pose3 t_corr = drl::makePose3(-14.5, -3.7, 0, 0, 0, 0.0268);
  for (auto& p : gt) p.pose = t_corr * p.pose;
  ToolInputs in;
  in.est_file = (dir / "est.tum").string();
  in.gt_file = (dir / "gt.tum").string();
  drl::writeTumTrajectory(in.est_file, est);
  drl::writeTumTrajectory(in.gt_file, gt);
  return in;
}

std::string readText(const std::string& path) {
  const auto bytes = readBytes(path);
  return {bytes.begin(), bytes.end()};
}

}  // namespace

TEST_CASE("drl_evaluate tool: summary, JSON, CSV, and exit code 2 on bad input") {
  const auto dir = drl::test::scratchDir("evaluation_tool");
  const ToolInputs in = writeToolInputs(dir);
  const std::string& est_file = in.est_file;
  const std::string& gt_file = in.gt_file;
  const auto json = dir / "summary.json";
  const auto csv = dir / "errors.csv";
  const std::string out = (dir / "stdout.txt").string();

  // --opt=value and --opt value alike.
  const int rc = runTool(quote(est_file) + " " + quote(gt_file) + in.options +
                         " --sensor-updates=200 --json " + quote(json.string()) + " --errors-csv " +
                         quote(csv.string()) + " > " + quote(out));
  CHECK(rc == 0);

  const std::string text = readText(out);
  CHECK_THAT(text, Catch::Contains("scored:        161"));
  CHECK_THAT(text, Catch::Contains("coverage:      80.50 % (161 estimates / 200 sensor updates"));
  CHECK_THAT(text, Catch::Contains("translation (mm)"));

  const std::string jtext = readText(json.string());
  CHECK_THAT(jtext, Catch::Contains("\"scored\": 161"));
  CHECK_THAT(jtext, Catch::Contains("\"coverage\": 0.805"));
  CHECK_THAT(jtext, Catch::Contains("\"translation_error_mm\": {\"count\": 161"));

  std::ifstream cs(csv);
  std::string header;
  std::getline(cs, header);
  CHECK(header == "t,trans_err_m,rot_err_deg,est_x,est_y,est_yaw_rad,gt_x,gt_y,gt_yaw_rad");
  int rows = 0;
  for (std::string line; std::getline(cs, line);) ++rows;
  CHECK(rows == 161);

  // Alignment + offset search from the tool.
  CHECK(runTool(quote(est_file) + " " + quote(gt_file) + " --align --search-time-offset 0.3 > " +
                quote(out)) == 0);
  const std::string atext = readText(out);
  CHECK_THAT(atext, Catch::Contains("(searched)"));
  CHECK_THAT(atext, Catch::Contains("alignment:"));

  // Bad input.
  const std::string quiet = " > /dev/null 2>&1";
  CHECK(runTool(quote((dir / "missing.tum").string()) + " " + quote(gt_file) + quiet) == 2);
  {
    std::ofstream bad(dir / "bad.tum");
    bad << "# comment\n0.0 1 2 3 0 0 0 1\n0.1 1 2 three 0 0 0 1\n";
  }
  CHECK(runTool(quote((dir / "bad.tum").string()) + " " + quote(gt_file) + quiet) == 2);
  { std::ofstream empty(dir / "empty.tum"); }
  CHECK(runTool(quote((dir / "empty.tum").string()) + " " + quote(gt_file) + quiet) == 2);
  CHECK(runTool(quote(est_file) + " " + quote(gt_file) + " --gt-time-offset 1000" + quiet) == 2);
  CHECK(runTool(quote(est_file) + " " + quote(gt_file) + " --no-such-option" + quiet) == 2);
  CHECK(runTool(quote(est_file) + quiet) == 2);
  CHECK(runTool(quote(est_file) + " " + quote(gt_file) + " " + quote(gt_file) + quiet) == 2);
  CHECK(runTool(quote(est_file) + " " + quote(gt_file) + " --mode 4dof" + quiet) == 2);
  CHECK(runTool(quote(est_file) + " " + quote(gt_file) + " --gt-correction '1 2'" + quiet) == 2);
  for (const char* bad_number :
       {" --gt-time-offset nan", " --gt-time-offset 0.1s", " --max-gt-gap 0",
        " --search-time-offset -1", " --sensor-updates 0", " --sensor-updates 2.5", " --json"}) {
    INFO(bad_number);
    CHECK(runTool(quote(est_file) + " " + quote(gt_file) + bad_number + quiet) == 2);
  }
  CHECK(runTool(std::string("--help") + quiet) == 0);
}

TEST_CASE("drl_evaluate --plot: a 1200 px wide PNG over the map (needs python3 + matplotlib)") {
  const auto dir = drl::test::scratchDir("evaluation_plot");
  const ToolInputs in = writeToolInputs(dir);
  // A 10 m x 6 m room around the figure-eight, walls one 5 cm cell thick.
  drl::OccupancyGrid map;
  map.resolution = 0.05;
  map.origin = Eigen::Translation2d(-5.0, -3.0) * Eigen::Rotation2Dd(0.02);
  map.width = 200;
  map.height = 120;
  map.cells.assign(200 * 120, drl::OccupancyGrid::kFree);
  for (int i = 0; i < map.width; ++i) map.at(i, 0) = map.at(i, map.height - 1) = 100;
  for (int j = 0; j < map.height; ++j) map.at(0, j) = map.at(map.width - 1, j) = 100;
  const std::string map_yaml = (dir / "room.yaml").string();
  drl::writeOccupancyGrid(map, map_yaml);
  const auto png = dir / "plot.png";
  const std::string inputs = quote(in.est_file) + " " + quote(in.gt_file) + in.options;
  const std::string plot = " --plot " + quote(png.string()) + " --map " + quote(map_yaml);
  const std::string log = (dir / "log.txt").string();

  try {
    drl::eval::findPlotPython();
  } catch (const drl::Error& e) {
    WARN("SKIPPED: " << e.what());
    CHECK(runTool(inputs + plot + " > " + quote(log) + " 2>&1") == 2);
    CHECK_THAT(readText(log), Catch::Contains("matplotlib"));
    CHECK_FALSE(std::filesystem::exists(png));
    return;
  }
  const int rc = runTool(inputs + plot + " --title 'figure-eight' > " + quote(log) + " 2>&1");
  INFO(readText(log));
  REQUIRE(rc == 0);

  REQUIRE(std::filesystem::exists(png));
  const auto [file_w, file_h] = pngHeaderSize(readBytes(png));
  CHECK(file_w == 1200);
  CHECK(file_h > 600);
  const DecodedPng image = decodePng(png.string(), PNG_FORMAT_RGB);
  CHECK(image.width == 1200);
  CHECK(image.height > 600);
  REQUIRE(image.pixels.size() == static_cast<std::size_t>(image.width) * image.height * 3);
  // What the figure shows: the estimate in its blue (#1f5fbf) and the walls in dark grey (40).
  std::size_t blue = 0;
  std::size_t wall = 0;
  for (std::size_t i = 0; i < image.pixels.size(); i += 3) {
    const int r = image.pixels[i];
    const int g = image.pixels[i + 1];
    const int b = image.pixels[i + 2];
    if (std::abs(r - 0x1f) < 12 && std::abs(g - 0x5f) < 12 && std::abs(b - 0xbf) < 12) ++blue;
    if (std::abs(r - 40) < 6 && std::abs(g - 40) < 6 && std::abs(b - 40) < 6) ++wall;
  }
  CHECK(blue > 1000);
  CHECK(wall > 3000);

  // An unwritable figure: exit code 2, the message names the path, no file.
  const std::string unwritable = (dir / "no_such_folder" / "plot.png").string();
  CHECK(runTool(inputs + " --plot " + quote(unwritable) + " > " + quote(log) + " 2>&1") == 2);
  CHECK_THAT(readText(log), Catch::Contains(unwritable));
  CHECK_FALSE(std::filesystem::exists(unwritable));
}

}  // namespace test_evaluation
