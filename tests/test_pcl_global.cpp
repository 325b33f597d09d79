// Feature-based global localization (paper section 2.3): PCL keypoints and descriptors,
// descriptor matching and seeded RANSAC with pre-rejection, the map feature cache, and the
// Jarvis single-scan protocol (every 5th navigation scan alone, no prior).
// Links pcl_features and pcl_filters on top of drl::pcl.

// Under AddressSanitizer Eigen switches to its handmade aligned allocator, while Debian's PCL
// libraries use plain malloc. Eigen's out-of-line allocation functions are shared between the
// executable and PCL's shared libraries, so a block allocated on one side is freed on the other
// with the wrong function (ASan "bad-free" in SHOT's getLocalRF). glibc's and ASan's malloc both
// return 16-byte aligned blocks on x86-64, so plain malloc is right on both sides. This must come
// before the first Eigen include of the executable.
#include <drl/core/address_sanitizer.hpp>  // includes nothing: may precede Eigen
#if DRL_ADDRESS_SANITIZER && !defined(EIGEN_MALLOC_ALREADY_ALIGNED)
#define EIGEN_MALLOC_ALREADY_ALIGNED 1
#endif
#include <algorithm>
#include <catch2/catch.hpp>
#include <cstddef>
#include <cstdlib>
#include <drl/adapters/pcl_feature_global.hpp>
#include <drl/adapters/yaml_occupancy_grid.hpp>
#include <drl/eval/trajectory_evaluation.hpp>
#include <drl/filters/grid_map_normals.hpp>
#include <drl/pipeline/planar_localizer.hpp>
#include <drl/pipeline/planar_pipeline_config.hpp>
#include <drl/replay/dataset.hpp>
#include <drl/replay/scan_replay.hpp>
#include <drl/search/kdtree.hpp>
#include <drl/search/spatial_map.hpp>
#include <filesystem>
#include <fstream>
#include <optional>
#include <random>

#include "jarvis_recording.hpp"
#include "planar_scene.hpp"
#include "test_support.hpp"

namespace test_pcl_global {

namespace {

using PlanarMapT = drl::PlanarMap<drl::LookupGrid2>;
using SpatialMapT = drl::SpatialMap<drl::KdTree3>;
using Estimator = drl::FeatureGlobalEstimator<drl::descriptors::Fpfh>;

bool near(const drl::Pose3& a, const drl::Pose3& b, double metres, double deg) {
  const drl::Pose3 d = a.inverse(Eigen::Isometry) * b;
  return d.translation().norm() <= metres && drl::rotationAngle(d.linear()) <= drl::radians(deg);
}

const drl::OccupancyGrid& roomGrid() {
  static const drl::OccupancyGrid g = drl::test::rasterize(drl::test::roomSegments());
  return g;
}

PlanarMapT roomMap() {
  return PlanarMapT::fromCloud(drl::planarMapFromGrid(roomGrid(), 0.05), 1.5f);
}

/// A 2D scan of the synthetic room from `pose`, preprocessed as the pipeline does.
std::vector<Eigen::Vector2f> roomScan(const drl::Pose2& pose, unsigned seed = 3) {
  const auto raw = drl::test::scanFrom(drl::test::roomSegments(), pose, 720, 0.005, seed);
  std::vector<Eigen::Vector2f> out;
  auto pre = drl::makePlanarPreprocessor();
  pre.apply(raw, out);
  return out;
}

/// A 5 x 4 m room (floor and three walls) with boxes, a pillar and a ramp: points on a 3 cm
/// lattice, normals towards free space.
SpatialMapT spatialRoom() {
  SpatialMapT m;
  const float s = 0.03f;
  auto plane = [&](Eigen::Vector3f o, Eigen::Vector3f u, Eigen::Vector3f v, Eigen::Vector3f n) {
    const int nu = static_cast<int>(u.norm() / s), nv = static_cast<int>(v.norm() / s);
    for (int i = 0; i <= nu; ++i) {
      for (int j = 0; j <= nv; ++j) {
        m.points.push_back(o + u * (static_cast<float>(i) / nu) + v * (static_cast<float>(j) / nv));
        m.normals.push_back(n.normalized());
      }
    }
  };
  using V = Eigen::Vector3f;
  plane(V(0, 0, 0), V(5, 0, 0), V(0, 4, 0), V(0, 0, 1));   // floor
  plane(V(0, 0, 0), V(5, 0, 0), V(0, 0, 2), V(0, 1, 0));   // wall y = 0
  plane(V(0, 0, 0), V(0, 4, 0), V(0, 0, 2), V(1, 0, 0));   // wall x = 0
  plane(V(5, 0, 0), V(0, 4, 0), V(0, 0, 2), V(-1, 0, 0));  // wall x = 5
  auto box = [&](V lo, V hi) {
    const V d = hi - lo;
    plane(V(lo.x(), lo.y(), hi.z()), V(d.x(), 0, 0), V(0, d.y(), 0), V(0, 0, 1));
    plane(lo, V(d.x(), 0, 0), V(0, 0, d.z()), V(0, -1, 0));
    plane(V(lo.x(), hi.y(), lo.z()), V(d.x(), 0, 0), V(0, 0, d.z()), V(0, 1, 0));
    plane(lo, V(0, d.y(), 0), V(0, 0, d.z()), V(-1, 0, 0));
    plane(V(hi.x(), lo.y(), lo.z()), V(0, d.y(), 0), V(0, 0, d.z()), V(1, 0, 0));
  };
  box(V(0.5f, 0.5f, 0), V(1.3f, 1.0f, 0.6f));
  box(V(3.2f, 2.5f, 0), V(3.6f, 3.5f, 1.2f));
  box(V(1.8f, 2.8f, 0), V(2.3f, 3.2f, 0.3f));
  for (int a = 0; a < 60; ++a) {  // pillar, radius 0.2 m
    const float t = static_cast<float>(a) / 60.0f * 6.2831853f;
    const V n(std::cos(t), std::sin(t), 0);
    for (int z = 0; z <= 60; ++z) {
      m.points.push_back(V(4.0f, 1.0f, 0.03f * static_cast<float>(z)) + 0.2f * n);
      m.normals.push_back(n);
    }
  }
  plane(V(0.3f, 2.0f, 0), V(1.0f, 0, 0.5f), V(0, 0.8f, 0), V(-0.5f, 0, 1.0f));  // ramp
  m.build(1.0f);
  return m;
}

/// The map points within `radius` of the sensor, in the sensor frame, with noise.
std::vector<Eigen::Vector3f> crop(const SpatialMapT& m, const drl::Pose3& sensor, float radius,
                                  unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> n(0.0f, 0.005f);
  const drl::Pose3 inv = sensor.inverse(Eigen::Isometry);
  std::vector<Eigen::Vector3f> out;
  for (const auto& p : m.points) {
    if ((p - sensor.translation().cast<float>()).norm() > radius) continue;
    out.push_back((inv * p.cast<double>()).cast<float>() + Eigen::Vector3f(n(rng), n(rng), n(rng)));
  }
  return out;
}

/// Default parameters without wall-time limits: results must not depend on the machine's load
/// (the RANSAC has none unless ransac.max_time is set).
drl::PlanarPipelineConfig untimedConfig() {
  drl::PlanarPipelineConfig c;
  c = drl::test::withoutWallTimeLimits(c);  // results must not depend on load
  c.recovery.objective = drl::PlanarObjective::PointToLine;
  return c;
}

/// Refines each hypothesis as the Localizer's global stage does and keeps the best validated.
std::optional<drl::Pose3> refineAndValidate(const PlanarMapT& map,
                                            const std::vector<Eigen::Vector2f>& scan,
                                            const std::vector<drl::PoseHypothesis>& hypotheses) {
  const drl::PlanarPipelineConfig cfg = untimedConfig();
  const drl::Icp2<drl::PointToLine> icp(cfg.recovery.icp);
  const drl::EuclideanValidator validator;
  std::optional<drl::Pose3> best;
  double best_ratio = -1.0;
  for (const auto& h : hypotheses) {
    const auto r = icp.align(map, scan, h.pose);
    const auto v =
        validator.validate(cfg.localizer.global_validation, r, map, scan, h.pose, std::nullopt);
    if (v.accepted && v.inlier_ratio > best_ratio) {
      best_ratio = v.inlier_ratio;
      best = r.pose;
    }
  }
  return best;
}

}  // namespace

TEST_CASE("feature global: the known pose of a synthetic 2D scene is found") {
  const PlanarMapT map = roomMap();
  const drl::Pose2 truth = drl::makePose2(6.3, 2.2, 2.4);
  const auto scan = roomScan(truth);
  Estimator est;
  const auto hypotheses = est.estimate(map, scan);
  REQUIRE(!hypotheses.empty());
  CHECK(est.cacheReport().status == drl::FeatureCacheStatus::MemoryOnly);
  CHECK(est.lastStats().source_keypoints > 50);
  CHECK(hypotheses.size() <= static_cast<std::size_t>(est.config.ransac.max_hypotheses));
  bool any = false;
  for (std::size_t i = 0; i < hypotheses.size(); ++i) {
    const auto& h = hypotheses[i];
    CHECK(h.pose.translation().z() == 0.0);  // planar hypotheses are exact SE(2)
    CHECK(h.score >= est.config.ransac.inlier_fraction);
    if (i > 0) CHECK(h.score <= hypotheses[i - 1].score);
    for (std::size_t j = 0; j < i; ++j)
      CHECK_FALSE(near(h.pose, hypotheses[j].pose, 0.3, 10.0));  // distinct
    any = any || near(h.pose, drl::toPose3(truth), 0.15, 5.0);
  }
  CHECK(any);
  const auto refined = refineAndValidate(map, scan, hypotheses);
  REQUIRE(refined);
  CHECK(near(*refined, drl::toPose3(truth), 0.05, 1.0));

  SECTION("seeded: the same seed gives the same hypotheses, call after call") {
    const auto again = est.estimate(map, scan);
    REQUIRE(again.size() == hypotheses.size());
    for (std::size_t i = 0; i < again.size(); ++i) {
      CHECK(again[i].pose.isApprox(hypotheses[i].pose, 0.0));
      CHECK(again[i].score == hypotheses[i].score);
    }
    Estimator other;
    const auto copy = other.estimate(map, scan);
    REQUIRE(copy.size() == hypotheses.size());
    CHECK(copy[0].pose.isApprox(hypotheses[0].pose, 0.0));
  }
  SECTION("empty or tiny inputs give no hypothesis, not a crash") {
    CHECK(est.estimate(map, std::vector<Eigen::Vector2f>{}).empty());
    CHECK(est.estimate(map, std::vector<Eigen::Vector2f>{{1.0f, 1.0f}, {1.1f, 1.0f}}).empty());
  }
}

TEST_CASE("feature global: the Localizer relocalizes with it when it has no pose") {
  using L = drl::PlanarLocalizer<drl::PointToLine, drl::PointToLine, Estimator>;
  const drl::PlanarPipelineConfig cfg = untimedConfig();
  L loc(roomMap(), drl::makePlanarPreprocessor(), drl::Icp2<drl::PointToLine>(cfg.tracking.icp),
        drl::Icp2<drl::PointToLine>(cfg.recovery.icp), cfg.localizer);
  CHECK(loc.global.cacheReport().status == drl::FeatureCacheStatus::MemoryOnly);  // prepared once
  const drl::Pose2 truth = drl::makePose2(2.0, 4.5, -0.7);
  const auto raw = drl::test::scanFrom(drl::test::roomSegments(), truth, 720, 0.005, 9);
  const drl::UpdateReport r = loc.update(raw, drl::Pose3::Identity(), 1.0);
  CHECK(r.status == drl::Status::Relocalized);
  CHECK(near(r.pose, drl::toPose3(truth), 0.05, 1.0));
}

TEST_CASE("feature global: 6 DoF pose of a synthetic 3D scene crop") {
  const SpatialMapT map = spatialRoom();
  Estimator est(drl::spatialFeatureGlobalConfig());
  est.prepare(map);
  REQUIRE(est.mapFeatures().size() > 100);
  int found = 0;
  const drl::Pose3 sensors[] = {drl::makePose3(2.0, 1.5, 1.0, 0.05, -0.08, 1.1),
                                drl::makePose3(3.5, 1.2, 0.8, -0.1, 0.05, -2.3)};
  for (unsigned k = 0; k < 2; ++k) {
    const auto cloud = crop(map, sensors[k], 2.5f, k + 1);
    const auto hypotheses = est.estimate(map, cloud);
    INFO("crop " << k << ": " << cloud.size() << " points, " << est.lastStats().source_keypoints
                 << " keypoints, " << hypotheses.size() << " hypotheses");
    bool ok = false;
    for (const auto& h : hypotheses) ok = ok || near(h.pose, sensors[k], 0.10, 5.0);
    CHECK(ok);
    found += ok;
  }
  CHECK(found == 2);
}

TEST_CASE("feature global: every keypoint detector and descriptor runs") {
  const SpatialMapT map = spatialRoom();
  std::vector<Eigen::Vector3f> pts(map.points.begin(), map.points.end());
  drl::FeatureConfig fc = drl::spatialFeatureGlobalConfig().features;
  const drl::FeatureSurface surface =
      drl::makeFeatureSurface(pts, drl::FeatureSpace::Spatial, fc.surface, {});
  REQUIRE(surface.size() > 500);
  for (auto method : {drl::KeypointMethod::All, drl::KeypointMethod::Uniform,
                      drl::KeypointMethod::Iss3d, drl::KeypointMethod::Sift3d}) {
    fc.keypoints.method = method;
    fc.keypoints.iss_salient_radius = 0.3f;
    fc.keypoints.iss_non_max_radius = 0.2f;
    const auto keys = drl::detectKeypoints(surface, fc.keypoints);
    INFO(drl::toString(method) << ": " << keys.size() << " keypoints");
    CHECK(!keys.empty());
    CHECK(std::is_sorted(keys.begin(), keys.end()));
    for (int i : keys) CHECK(static_cast<std::size_t>(i) < surface.size());
  }
  // Planar ISS: PCL's would find nothing on lifted 2D points.
  {
    const PlanarMapT m2 = roomMap();
    std::vector<Eigen::Vector3f> lifted;
    for (const auto& p : m2.points) lifted.emplace_back(p.x(), p.y(), 0.0f);
    drl::FeatureConfig pc;
    const auto s2 = drl::makeFeatureSurface(lifted, drl::FeatureSpace::Planar, pc.surface, {});
    pc.keypoints.method = drl::KeypointMethod::Iss3d;
    const auto keys = drl::detectKeypoints(s2, pc.keypoints, drl::FeatureSpace::Planar);
    CHECK(keys.size() >= 5);  // corners of the room, the box, the pillar and the L
    CHECK(keys.size() < s2.size() / 4);
  }
  fc.keypoints.method = drl::KeypointMethod::Uniform;
  fc.keypoints.uniform_voxel = 0.5f;
  auto keys = drl::detectKeypoints(surface, fc.keypoints);
  REQUIRE(keys.size() > 40);
  keys.resize(40);  // enough to check each descriptor; ESF and the shape contexts are slow
  auto check = [&](auto tag, const char* name, int dim) {
    using D = decltype(tag);
    const drl::FeatureSet f = drl::computeDescriptors<D>(surface, keys, fc.descriptor);
    INFO(name << ": " << f.size() << " of " << keys.size());
    CHECK(f.descriptor == name);
    CHECK(f.dimension == dim);
    CHECK(f.size() >= keys.size() / 2);
    CHECK(f.descriptors.size() == f.size() * static_cast<std::size_t>(dim));
    CHECK(std::all_of(f.descriptors.begin(), f.descriptors.end(),
                      [](float v) { return std::isfinite(v); }));
    drl::DescriptorIndex<D> index;
    index.build(f);
    pcl::Indices idx;
    std::vector<float> d2;
    REQUIRE(index.nearest(f.descriptor_data(0), 1, idx, d2) == 1);
    CHECK(d2[0] == Approx(0.0f).margin(1e-6));
  };
  check(drl::descriptors::Fpfh{}, "fpfh", 33);
  check(drl::descriptors::Pfh{}, "pfh", 125);
  check(drl::descriptors::Shot{}, "shot", 352);
  check(drl::descriptors::ShapeContext3d{}, "3dsc", 1980);
  check(drl::descriptors::UniqueShapeContext{}, "usc", 1960);
  check(drl::descriptors::Esf{}, "esf", 640);
}

TEST_CASE("feature global: the map feature cache") {
  const auto dir = drl::test::scratchDir("pcl_global_cache");
  const std::string path = (dir / "room.features").string();
  const PlanarMapT map = roomMap();
  std::vector<std::string> warnings;
  drl::FeatureGlobalConfig cfg;
  cfg.cache_path = path;
  cfg.warn = [&](const std::string& w) { warnings.push_back(w); };

  Estimator first(cfg);
  first.prepare(map);
  CHECK(first.cacheReport().status == drl::FeatureCacheStatus::Created);
  CHECK(first.cacheReport().written);
  REQUIRE(std::filesystem::exists(path));
  CHECK_FALSE(std::filesystem::exists(path + ".tmp"));
  const auto size = std::filesystem::file_size(path);

  SECTION("a second prepare reads the file and gets the same features") {
    Estimator second(cfg);
    second.prepare(map);
    CHECK(second.cacheReport().status == drl::FeatureCacheStatus::Loaded);
    CHECK_FALSE(second.cacheReport().written);
    CHECK(second.mapFeatures().points == first.mapFeatures().points);
    CHECK(second.mapFeatures().normals == first.mapFeatures().normals);
    CHECK(second.mapFeatures().descriptors == first.mapFeatures().descriptors);
    const auto scan = roomScan(drl::makePose2(6.3, 2.2, 2.4));
    const auto a = first.estimate(map, scan), b = second.estimate(map, scan);
    REQUIRE(a.size() == b.size());
    for (std::size_t i = 0; i < a.size(); ++i) CHECK(a[i].pose.isApprox(b[i].pose, 0.0));
    CHECK(second.cacheReport().status ==
          drl::FeatureCacheStatus::Loaded);  // estimate did not re-prepare
    CHECK(warnings.empty());
  }
  SECTION("RANSAC parameters do not invalidate it") {
    drl::FeatureGlobalConfig c = cfg;
    c.ransac.max_iterations = 10;
    c.ransac.seed = 99;
    Estimator e(c);
    e.prepare(map);
    CHECK(e.cacheReport().status == drl::FeatureCacheStatus::Loaded);
  }
  SECTION("other feature parameters invalidate it") {
    drl::FeatureGlobalConfig c = cfg;
    c.features.descriptor.radius = 1.2f;
    Estimator e(c);
    e.prepare(map);
    CHECK(e.cacheReport().status == drl::FeatureCacheStatus::RecomputedStale);
    CHECK_THAT(e.cacheReport().message, Catch::Contains("parameters"));
    Estimator again(c);  // the rewritten cache now matches the new parameters
    again.prepare(map);
    CHECK(again.cacheReport().status == drl::FeatureCacheStatus::Loaded);
    CHECK(warnings.empty());
  }
  SECTION("changing the config after prepare() re-prepares on the next estimate") {
    Estimator e(cfg);
    e.prepare(map);
    REQUIRE(e.cacheReport().status == drl::FeatureCacheStatus::Loaded);
    e.config.features.keypoints.method = drl::KeypointMethod::Uniform;
    (void)e.estimate(map, roomScan(drl::makePose2(6.3, 2.2, 2.4)));
    CHECK(e.cacheReport().status == drl::FeatureCacheStatus::RecomputedStale);
    CHECK(e.mapFeatures().size() < first.mapFeatures().size());
  }
  SECTION("another map invalidates it") {
    PlanarMapT other = map;
    other.points.pop_back();
    other.normals.pop_back();
    other.build(1.5f);
    Estimator e(cfg);
    e.prepare(other);
    CHECK(e.cacheReport().status == drl::FeatureCacheStatus::RecomputedStale);
    CHECK_THAT(e.cacheReport().message, Catch::Contains("another map"));
    PlanarMapT moved = map;  // same count, one point moved
    moved.points[10].x() += 0.01f;
    moved.build(1.5f);
    Estimator f(cfg);
    f.prepare(moved);
    CHECK(f.cacheReport().status == drl::FeatureCacheStatus::RecomputedStale);
  }
  SECTION("a corrupt cache is recomputed with a warning, or rejected with a clear error") {
    auto damage = [&](int how) {
      if (how == 0) {  // truncated
        std::filesystem::resize_file(path, size / 2);
      } else if (how == 1) {  // one payload byte flipped
        std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
        f.seekg(static_cast<std::streamoff>(size - 100));
        char c = 0;
        f.read(&c, 1);
        f.seekp(static_cast<std::streamoff>(size - 100));
        c = static_cast<char>(c ^ 0x5a);
        f.write(&c, 1);
      } else if (how == 2) {  // not a cache at all
        std::ofstream(path, std::ios::trunc) << "hello";
      } else {  // a section claiming an absurd number of keypoints (the first one's count)
        std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
        const std::uint64_t huge = 1ull << 60;
        f.seekp(static_cast<std::streamoff>(sizeof(drl::cache_detail::Header)));
        f.write(reinterpret_cast<const char*>(&huge), sizeof huge);
      }
    };
    for (int how = 0; how < 4; ++how) {
      INFO("damage " << how);
      Estimator rewrite(cfg);  // restore a good cache
      std::filesystem::remove(path);
      rewrite.prepare(map);
      damage(how);
      warnings.clear();
      Estimator e(cfg);
      REQUIRE_NOTHROW(e.prepare(map));
      CHECK(e.cacheReport().status == drl::FeatureCacheStatus::RecomputedCorrupt);
      CHECK(warnings.size() == 1);
      CHECK(e.mapFeatures().size() == first.mapFeatures().size());
      Estimator reread(cfg);  // it was rewritten
      reread.prepare(map);
      CHECK(reread.cacheReport().status == drl::FeatureCacheStatus::Loaded);

      damage(how);
      drl::FeatureGlobalConfig strict = cfg;
      strict.corrupt_cache = drl::CorruptCachePolicy::Throw;
      Estimator s(strict);
      CHECK_THROWS_WITH(s.prepare(map), Catch::Contains("corrupt") && Catch::Contains(path));
    }
  }
  SECTION("an unwritable cache location warns and still localizes") {
    drl::FeatureGlobalConfig c = cfg;
    c.cache_path = (dir / "missing_dir" / "room.features").string();
    Estimator e(c);
    e.prepare(map);
    CHECK(e.cacheReport().status == drl::FeatureCacheStatus::Created);
    CHECK_FALSE(e.cacheReport().written);
    CHECK(warnings.size() == 1);
    CHECK(!e.estimate(map, roomScan(drl::makePose2(6.3, 2.2, 2.4))).empty());
  }
}

TEST_CASE("feature global: Jarvis single-scan global localization (every 5th scan, no prior)") {
  const auto jarvis = drl::test::loadJarvisCircularPathFast("pcl_global_jarvis");
  if (!jarvis) return;
  const auto& [data, grid] = *jarvis;
  const drl::PlanarPipelineConfig cfg = untimedConfig();
  using L = drl::PlanarLocalizer<drl::PointToLine, drl::PointToLine, Estimator>;
  L pristine = drl::makePlanarLocalizer<L>(grid, cfg);
  pristine.global.config.cache_path =
      (drl::test::scratchDir("pcl_global_jarvis_cache") / "i-108_10mm.features").string();
  pristine.setMap(pristine.map());  // prepare again, now with the cache
  REQUIRE(pristine.global.cacheReport().status == drl::FeatureCacheStatus::Created);

  const drl::Pose3 correction = drl::test::jarvisGroundTruthCorrection();
  const drl::Trajectory truth = drl::eval::sortedByStamp(data.ground_truth);
  int total = 0, ok = 0, wrong = 0;
  std::vector<double> update_ms;  // search + refinement + validation + ranking, whole update
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    int seed_ok = 0, seed_total = 0;
    drl::ScanReplay r(data, {"/driver_laser_navigation/laser_scan"}, cfg.assembly);
    for (std::size_t k = 0; k < r.size(); k += 5) {
      const std::optional<drl::ReplayInput> in = r.inputIfCovered(k);
      if (!in) continue;
      const auto gt = drl::eval::interpolateAt(truth, in->stamp - 0.135, 0.5);
      if (!gt) continue;
      L loc = pristine;  // no pose: the update runs global localization
      loc.global.config.ransac.seed = seed;
      const drl::UpdateReport rep = loc.update(*in->cloud, in->odometry, in->stamp);
      ++seed_total;
      update_ms.push_back(rep.timings.total * 1e3);
      if (rep.status != drl::Status::Relocalized) continue;
      const drl::Pose3 expected = correction.inverse(Eigen::Isometry) * *gt;
      if (near(rep.pose, expected, 0.10, 3.0)) {
        ++seed_ok;
      } else {
        ++wrong;
        const drl::Pose3 d = expected.inverse(Eigen::Isometry) * rep.pose;
        UNSCOPED_INFO("seed " << seed << " scan " << k << ": accepted a wrong pose, "
                              << d.translation().norm() << " m, "
                              << drl::degrees(drl::rotationAngle(d.linear())) << " deg");
      }
    }
    INFO("seed " << seed << ": " << seed_ok << "/" << seed_total);
    CHECK(seed_ok >= 0.95 * seed_total);
    ok += seed_ok;
    total += seed_total;
  }
  std::sort(update_ms.begin(), update_ms.end());
  WARN("feature global on Jarvis (3 RANSAC seeds): "
       << ok << "/" << total << " within 10 cm / 3 deg, " << wrong
       << " wrong accepted; update median " << update_ms[update_ms.size() / 2] << " ms, max "
       << update_ms.back() << " ms");
  CHECK(total >= 120);
  CHECK(ok >= 0.97 * total);
  CHECK(wrong == 0);  // validation never accepts a wrong pose
  CHECK(pristine.global.cacheReport().keypoints > 500);
}

}  // namespace test_pcl_global
