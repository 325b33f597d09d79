// Tests of the trajectory evaluation library (statistics, interpolation, corrections, time
// offsets, alignment), of the PNG writer, and of the drl_evaluate tool end to end.

#include <sys/wait.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "drl/core/pose.hpp"
#include "drl/eval/evaluation_plot.hpp"
#include "drl/eval/plot.hpp"
#include "drl/eval/png_writer.hpp"
#include "drl/eval/rigid_alignment.hpp"
#include "drl/eval/statistics.hpp"
#include "drl/eval/trajectory_evaluation.hpp"
#include "drl/replay/tum_trajectory.hpp"
#include "test_support.hpp"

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

// --- A small inflater (stored and fixed-Huffman blocks), independent of the encoder. ---------
struct BitReader {
  const std::vector<std::uint8_t>& data;
  std::size_t pos = 0;
  int bit = 0;
  std::uint32_t bits(int n) {
    std::uint32_t v = 0;
    for (int i = 0; i < n; ++i) {
      if (pos >= data.size()) throw std::runtime_error("inflate: out of data");
      v |= static_cast<std::uint32_t>((data[pos] >> bit) & 1) << i;
      if (++bit == 8) {
        bit = 0;
        ++pos;
      }
    }
    return v;
  }
  void alignByte() {
    if (bit != 0) {
      bit = 0;
      ++pos;
    }
  }
};

int fixedLitLen(BitReader& br) {
  std::uint32_t code = 0;
  for (int len = 1; len <= 9; ++len) {
    code = (code << 1) | br.bits(1);
    if (len == 7 && code <= 0x17) return 256 + static_cast<int>(code);
    if (len == 8 && code >= 0x30 && code <= 0xBF) return static_cast<int>(code - 0x30);
    if (len == 8 && code >= 0xC0 && code <= 0xC7) return 280 + static_cast<int>(code - 0xC0);
    if (len == 9 && code >= 0x190) return 144 + static_cast<int>(code - 0x190);
  }
  throw std::runtime_error("inflate: bad code");
}

std::vector<std::uint8_t> zlibInflate(const std::vector<std::uint8_t>& z) {
  static const int len_base[29] = {3,  4,  5,  6,  7,  8,  9,  10, 11,  13,  15,  17,  19,  23, 27,
                                   31, 35, 43, 51, 59, 67, 83, 99, 115, 131, 163, 195, 227, 258};
  static const int len_extra[29] = {0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2,
                                    2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0};
  static const int dist_base[30] = {1,    2,    3,    4,    5,    7,    9,    13,    17,    25,
                                    33,   49,   65,   97,   129,  193,  257,  385,   513,   769,
                                    1025, 1537, 2049, 3073, 4097, 6145, 8193, 12289, 16385, 24577};
  static const int dist_extra[30] = {0, 0, 0, 0, 1, 1, 2, 2,  3,  3,  4,  4,  5,  5,  6,
                                     6, 7, 7, 8, 8, 9, 9, 10, 10, 11, 11, 12, 12, 13, 13};
  REQUIRE(z.size() >= 6);
  REQUIRE((z[0] * 256 + z[1]) % 31 == 0);
  REQUIRE((z[0] & 0x0F) == 8);
  BitReader br{z, 2, 0};
  std::vector<std::uint8_t> out;
  bool final = false;
  while (!final) {
    final = br.bits(1) == 1;
    const std::uint32_t type = br.bits(2);
    if (type == 0) {
      br.alignByte();
      const std::uint32_t len = br.bits(16);
      const std::uint32_t nlen = br.bits(16);
      if ((len ^ nlen) != 0xFFFF) throw std::runtime_error("inflate: bad stored length");
      for (std::uint32_t i = 0; i < len; ++i) out.push_back(static_cast<std::uint8_t>(br.bits(8)));
    } else if (type == 1) {
      for (;;) {
        const int sym = fixedLitLen(br);
        if (sym < 256) {
          out.push_back(static_cast<std::uint8_t>(sym));
        } else if (sym == 256) {
          break;
        } else {
          const int li = sym - 257;
          const int len = len_base[li] + static_cast<int>(br.bits(len_extra[li]));
          std::uint32_t dc = 0;
          for (int i = 0; i < 5; ++i) dc = (dc << 1) | br.bits(1);
          const int dist = dist_base[dc] + static_cast<int>(br.bits(dist_extra[dc]));
          if (static_cast<std::size_t>(dist) > out.size())
            throw std::runtime_error("inflate: bad distance");
          for (int i = 0; i < len; ++i)
            out.push_back(out[out.size() - static_cast<std::size_t>(dist)]);
        }
      }
    } else {
      FAIL("unexpected deflate block type " << type);
    }
  }
  br.alignByte();
  const std::uint32_t adler = br.bits(8) << 24 | br.bits(8) << 16 | br.bits(8) << 8 | br.bits(8);
  std::uint32_t a = 1, b = 0;
  for (std::uint8_t c : out) {
    a = (a + c) % 65521;
    b = (b + a) % 65521;
  }
  CHECK(adler == ((b << 16) | a));
  return out;
}

std::uint32_t bigEndian(const std::vector<std::uint8_t>& d, std::size_t at) {
  return static_cast<std::uint32_t>(d[at]) << 24 | static_cast<std::uint32_t>(d[at + 1]) << 16 |
         static_cast<std::uint32_t>(d[at + 2]) << 8 | d[at + 3];
}

/// Walks a PNG's chunks (checking each CRC) and returns the decoded scanlines.
std::vector<std::uint8_t> decodePng(const std::vector<std::uint8_t>& png, std::uint32_t& width,
                                    std::uint32_t& height) {
  const std::vector<std::uint8_t> signature{0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  REQUIRE(png.size() > 8);
  REQUIRE(std::equal(signature.begin(), signature.end(), png.begin()));
  std::vector<std::uint8_t> idat;
  std::size_t p = 8;
  bool ended = false;
  while (p + 12 <= png.size()) {
    const std::uint32_t n = bigEndian(png, p);
    const std::string type(png.begin() + static_cast<std::ptrdiff_t>(p + 4),
                           png.begin() + static_cast<std::ptrdiff_t>(p + 8));
    REQUIRE(p + 12 + n <= png.size());
    CHECK(drl::eval::crc32(png.data() + p + 4, n + 4) == bigEndian(png, p + 8 + n));
    if (type == "IHDR") {
      width = bigEndian(png, p + 8);
      height = bigEndian(png, p + 12);
      CHECK(png[p + 16] == 8);  // bit depth
      CHECK(png[p + 17] == 2);  // RGB
    } else if (type == "IDAT") {
      idat.insert(idat.end(), png.begin() + static_cast<std::ptrdiff_t>(p + 8),
                  png.begin() + static_cast<std::ptrdiff_t>(p + 8 + n));
    } else if (type == "IEND") {
      ended = true;
    }
    p += 12 + n;
  }
  CHECK(ended);
  return zlibInflate(idat);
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

TEST_CASE("alignment and time-offset search: gt = T * est, shifted by 0.2 s") {
  SECTION("3 DoF: planar transform") {
    const Pose3 t = drl::makePose3(-7.3, 4.1, 0.0, 0.0, 0.0, 2.2);
    const Trajectory est = sampled(0.0, 25.0, 0.125, [](double s) { return lissajous(s); });
    // The ground-truth sample stamped tau holds the pose of time tau - 0.2: S = +0.2.
    const Trajectory gt = sampled(
        -1.0, 26.0, 0.01, [&](double s) { return t * lissajous(s); }, 0.2);
    EvaluationOptions o;
    o.align = true;
    o.search_time_offset = 0.5;
    const auto r = drl::eval::evaluate(est, gt, o);
    CHECK(r.time_offset == Approx(0.2).margin(0.005));
    CHECK(r.translation.mean < 1e-3);
    CHECK(maxError(r, true) < drl::radians(0.1));
    CHECK(r.alignment.isApprox(t.inverse(), 1e-3));
    CHECK(r.scored == est.size());

    // Without the search the fixed (wrong) offset leaves a clear error.
    o.search_time_offset = 0.0;
    CHECK(drl::eval::evaluate(est, gt, o).translation.mean > 0.05);
  }
  SECTION("6 DoF: spatial transform") {
    const Pose3 t = drl::makePose3(1.5, -0.7, 2.0, 0.4, -0.3, 0.9);
    const Trajectory est = sampled(0.0, 25.0, 0.125, [](double s) { return lissajous(s, true); });
    const Trajectory gt = sampled(
        -1.0, 26.0, 0.01, [&](double s) { return t * lissajous(s, true); }, 0.2);
    EvaluationOptions o;
    o.mode = ErrorMode::Full6Dof;
    o.align = true;
    o.search_time_offset = 0.5;
    const auto r = drl::eval::evaluate(est, gt, o);
    CHECK(r.time_offset == Approx(0.2).margin(0.005));
    CHECK(r.translation.mean < 1e-3);
    CHECK(maxError(r, true) < drl::radians(0.1));
    CHECK(r.alignment.isApprox(t.inverse(), 1e-3));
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

TEST_CASE("PNG writer: checksums, chunk layout and both deflate modes round-trip") {
  const std::string digits = "123456789";
  CHECK(drl::eval::crc32(reinterpret_cast<const std::uint8_t*>(digits.data()), digits.size()) ==
        0xCBF43926U);
  const std::string wiki = "Wikipedia";
  CHECK(drl::eval::adler32(reinterpret_cast<const std::uint8_t*>(wiki.data()), wiki.size()) ==
        0x11E60398U);

  // A canvas with flat areas, lines and text, plus noise so both literals and matches occur.
  drl::eval::Canvas c(301, 117);
  c.line(3, 4, 290, 100, drl::eval::colors::kBlue, 2.5);
  c.text(10, 10, "x (m) 12.5 \u00b1 0.3\u00b0", drl::eval::colors::kBlack, 2);
  std::uint32_t state = 12345;
  for (int i = 0; i < 500; ++i) {
    state = state * 1664525U + 1013904223U;
    c.blend(static_cast<int>(state % 301), static_cast<int>((state >> 12) % 117),
            drl::eval::Rgb{static_cast<std::uint8_t>(state >> 24), 7, 99});
  }
  std::vector<std::uint8_t> expected;
  for (int y = 0; y < c.height(); ++y) {
    expected.push_back(0);
    for (int x = 0; x < c.width(); ++x) {
      const auto px = c.get(x, y);
      expected.insert(expected.end(), {px.r, px.g, px.b});
    }
  }
  for (auto mode : {drl::eval::PngCompression::Stored, drl::eval::PngCompression::FixedHuffman}) {
    const auto png = drl::eval::encodePng(c.width(), c.height(), c.rgb(), mode);
    std::uint32_t w = 0, h = 0;
    const auto raw = decodePng(png, w, h);
    CHECK(w == 301);
    CHECK(h == 117);
    CHECK(raw == expected);
    if (mode == drl::eval::PngCompression::FixedHuffman) CHECK(png.size() < expected.size() / 4);
  }
  // More than one stored block (65535 bytes each).
  const std::vector<std::uint8_t> big(200 * 150 * 3, 200);
  std::uint32_t w = 0, h = 0;
  CHECK(decodePng(drl::eval::encodePng(200, 150, big, drl::eval::PngCompression::Stored), w, h)
            .size() == 150 * (200 * 3 + 1));
  CHECK_THROWS_AS(drl::eval::encodePng(10, 10, big), drl::Error);
}

TEST_CASE("plot helpers: nice ticks and number formatting") {
  const auto t = drl::eval::niceTicks(-0.3, 2.35, 5);
  CHECK(t.step == Approx(0.5));
  REQUIRE(t.values.size() == 5);
  CHECK(t.values.front() == Approx(0.0));
  CHECK(t.values.back() == Approx(2.0));
  CHECK(t.decimals == 1);
  CHECK(drl::eval::niceTicks(0, 1000, 5).step == Approx(200));
  CHECK(drl::eval::formatNumber(-0.00001, 2) == "0.00");
  CHECK(drl::eval::formatNumber(-1.25, 1) == "-1.2");
}

TEST_CASE("drl_evaluate tool: summary, JSON, CSV and PNG, and exit code 2 on bad input") {
  const auto dir = drl::test::scratchDir("evaluation_tool");
  const Trajectory est = sampled(0.0, 20.0, 0.125, [](double t) { return lissajous(t); });
  Trajectory gt = sampled(
      -1.0, 21.0, 0.01, [](double t) { return lissajous(t); }, -0.135);
  const Pose3 t_corr = drl::makePose3(-14.5, -3.7, 0, 0, 0, 0.0268);
  for (auto& p : gt) p.pose = t_corr * p.pose;
  const std::string est_file = (dir / "est.tum").string();
  const std::string gt_file = (dir / "gt.tum").string();
  drl::writeTumTrajectory(est_file, est);
  drl::writeTumTrajectory(gt_file, gt);
  const auto png = dir / "plot.png";
  const auto json = dir / "summary.json";
  const auto csv = dir / "errors.csv";
  const std::string out = (dir / "stdout.txt").string();

  const int rc = runTool(quote(est_file) + " " + quote(gt_file) +
                         " --gt-correction '-14.5 -3.7 0.0268' --gt-time-offset -0.135"
                         " --sensor-updates 200 --plot " +
                         quote(png.string()) + " --json " + quote(json.string()) +
                         " --errors-csv " + quote(csv.string()) + " > " + quote(out));
  CHECK(rc == 0);

  std::ifstream summary(out);
  const std::string text((std::istreambuf_iterator<char>(summary)),
                         std::istreambuf_iterator<char>());
  CHECK_THAT(text, Catch::Contains("scored:        161"));
  CHECK_THAT(text, Catch::Contains("coverage:      80.50 % (161 estimates / 200 sensor updates"));
  CHECK_THAT(text, Catch::Contains("translation (mm)"));

  REQUIRE(std::filesystem::exists(png));
  const auto bytes = readBytes(png);
  REQUIRE(bytes.size() > 33);
  const std::vector<std::uint8_t> signature{0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  CHECK(std::equal(signature.begin(), signature.end(), bytes.begin()));
  CHECK(std::string(bytes.begin() + 12, bytes.begin() + 16) == "IHDR");
  CHECK(bigEndian(bytes, 16) == 1200);
  CHECK(bigEndian(bytes, 20) > 600);
  std::uint32_t w = 0, h = 0;
  const auto raw = decodePng(bytes, w, h);
  CHECK(raw.size() == static_cast<std::size_t>(h) * (w * 3 + 1));

  std::ifstream js(json);
  const std::string jtext((std::istreambuf_iterator<char>(js)), std::istreambuf_iterator<char>());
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
  std::ifstream aligned(out);
  const std::string atext((std::istreambuf_iterator<char>(aligned)),
                          std::istreambuf_iterator<char>());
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
  CHECK(runTool(quote(est_file) + " " + quote(gt_file) + " --mode 4dof" + quiet) == 2);
  CHECK(runTool(quote(est_file) + " " + quote(gt_file) + " --gt-correction '1 2'" + quiet) == 2);
  CHECK(runTool(std::string("--help") + quiet) == 0);
}
