#pragma once
// Feature-based global localization for the Localizer's Global slot (paper section 2.3):
// keypoints and descriptors on the map (computed once, cached in a file next to the map) and
// on the sensor cloud, descriptor matching through a kd-tree, then RANSAC with pre-rejection
// (Buch, Kraft, Kamarainen, Petersen and Krueger, "Pose estimation using local structure-
// specific shape and appearance context", ICRA 2013 - PCL's SampleConsensusPrerejective)
// returning several distinct pose hypotheses with scores.
//
// The RANSAC is implemented here rather than with pcl::SampleConsensusPrerejective because:
//  - it must be seeded and reproducible (PCL's draws from the global std::rand);
//  - the Localizer refines and validates several hypotheses, PCL keeps only the best;
//  - 3 DoF maps need SE(2) hypotheses: two correspondences are a minimal sample there, which
//    needs far fewer iterations than three (inlier ratio w: w^2 instead of w^3 per sample);
//  - hypotheses are scored against the map's own search structure (the dense map, O(1)
//    lookup grid in 2D) instead of a kd-tree over the map keypoints.
// Buch et al.'s pre-rejection is kept: a sample is discarded before any scoring when the edge
// lengths of the source and map polygons differ by more than the similarity threshold, and
// (an addition, cheap with oriented normals) when a sampled normal does not map onto its
// correspondence's normal.
//
// 2D maps (PlanarMap) are lifted to z = 0 with normals (nx, ny, 0); 3D maps (SpatialMap) are
// used as they are. The source cloud is in the robot frame: its normals are oriented towards
// the origin (the sensor), map normals along the map's own normals (towards free space), or,
// for a 3D map without normals, towards the centre of its bounding box.

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <limits>
#include <memory>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <system_error>
#include <type_traits>
#include <vector>

#include "drl/adapters/pcl_features.hpp"
#include "drl/core/error.hpp"
#include "drl/core/pose.hpp"
#include "drl/core/pose_hypothesis.hpp"
#include "drl/search/nearest.hpp"

namespace drl {

struct FeatureRansacConfig {
  int max_iterations = 50000;  // samples drawn (pre-rejected ones included)
  /// Stops once a sample of correct correspondences would have been drawn with this
  /// probability, given the best hypothesis's share of consistent correspondences (the
  /// standard RANSAC bound; 0 disables and always runs max_iterations).
  double confidence = 0.999;
  int min_iterations = 1000;
  /// Each source keypoint is matched to this many nearest map descriptors; a sample picks one
  /// of them at random (Buch et al.'s "correspondence randomness").
  int correspondence_randomness = 3;
  /// Pre-rejection: edge lengths of the sampled source and map polygons must agree within this
  /// ratio (1 = identical).
  float similarity_threshold = 0.9f;
  /// Pre-rejection: angle between a rotated source normal and its map normal; >= pi disables.
  float max_normal_angle = static_cast<float>(radians(45.0));
  float min_sample_distance = 0.3f;  // m between the sampled source keypoints
  /// A source point is an inlier when a map point lies within this distance.
  float inlier_distance = 0.1f;
  /// Hypotheses need at least this fraction of inliers among the scoring points.
  float inlier_fraction = 0.3f;
  std::uint32_t max_score_points = 250;  // source points hypotheses are scored on
  std::uint64_t seed = 1;  // every estimate() starts from this seed: same input, same output
  double max_time = 0.0;   // s; > 0 stops early (then no longer reproducible)
  int max_hypotheses = 5;
  /// Hypotheses closer than both of these to a better one are dropped (distinct poses).
  double hypothesis_min_translation = 0.3;  // m
  double hypothesis_min_rotation = radians(10.0);
};

enum class CorruptCachePolicy { Recompute, Throw };

struct FeatureGlobalConfig {
  FeatureConfig features;
  FeatureRansacConfig ransac;
  /// File caching the map features ("" = memory only). A cache computed from another map or
  /// other feature parameters is recomputed and overwritten.
  std::string cache_path;
  CorruptCachePolicy corrupt_cache = CorruptCachePolicy::Recompute;
  /// Receives warnings (corrupt or unwritable cache); null prints them to std::cerr.
  std::function<void(const std::string&)> warn;
};

/// The defaults above are tuned for 2D laser maps (Jarvis: 5 cm surface, FPFH radius 1.5 m).
/// These worked on 3D maps of a few metres (ASL flying arena crops, 10 cm surface).
inline FeatureGlobalConfig spatialFeatureGlobalConfig() {
  FeatureGlobalConfig c;
  c.features.surface.voxel = 0.1f;
  c.features.surface.normal_radius = 0.25f;
  c.features.keypoints.method = KeypointMethod::Uniform;
  c.features.keypoints.uniform_voxel = 0.2f;
  c.features.descriptor.radius = 0.6f;
  c.ransac.inlier_distance = 0.05f;
  c.ransac.min_sample_distance = 0.3f;
  c.ransac.max_score_points = 200;
  return c;
}

/// What prepare() did with the cache.
enum class FeatureCacheStatus {
  NotPrepared,
  MemoryOnly,         // no cache_path
  Loaded,             // read from the cache file
  Created,            // no cache file: computed and written
  RecomputedStale,    // cache of another map or other parameters: recomputed and rewritten
  RecomputedCorrupt,  // unreadable cache: recomputed and rewritten (with a warning)
};

inline const char* toString(FeatureCacheStatus s) {
  switch (s) {
    case FeatureCacheStatus::NotPrepared:
      return "not_prepared";
    case FeatureCacheStatus::MemoryOnly:
      return "memory_only";
    case FeatureCacheStatus::Loaded:
      return "loaded";
    case FeatureCacheStatus::Created:
      return "created";
    case FeatureCacheStatus::RecomputedStale:
      return "recomputed_stale";
    case FeatureCacheStatus::RecomputedCorrupt:
      return "recomputed_corrupt";
  }
  return "?";
}

struct FeatureCacheReport {
  FeatureCacheStatus status = FeatureCacheStatus::NotPrepared;
  std::string path;
  std::string message;  // why a cache was not used, or why it could not be written
  bool written = false;
  std::size_t keypoints = 0;
  double seconds = 0.0;  // prepare() wall time
};

struct FeatureGlobalStats {
  std::size_t source_surface_points = 0;
  std::size_t source_keypoints = 0;
  std::size_t correspondences = 0;
  int iterations = 0;
  int required_iterations = 0;  // from the confidence bound (0: not reached / disabled)
  int prerejected = 0;          // samples discarded before scoring
  int scored = 0;               // hypotheses scored against the map
  std::size_t hypotheses = 0;
  double features_time = 0.0;  // s
  double matching_time = 0.0;
  double ransac_time = 0.0;
};

namespace feature_detail {

struct Fnv1a {
  std::uint64_t h = 1469598103934665603ull;
  void bytes(const void* data, std::size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) {
      h ^= p[i];
      h *= 1099511628211ull;
    }
  }
  // 64-bit words at a time: the map hash runs on every estimate() call.
  void words(const float* data, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) {
      h ^= std::bit_cast<std::uint32_t>(data[i]);
      h *= 1099511628211ull;
    }
  }
};

/// Identity of a map: point count, bounding box and a hash of the points and normals.
struct MapFingerprint {
  std::uint64_t points = 0;
  std::array<float, 6> bbox{};  // min xyz, max xyz
  std::uint64_t hash = 0;
  bool operator==(const MapFingerprint&) const = default;
};

template <class Vec>
MapFingerprint fingerprint(const std::vector<Vec>& points, const std::vector<Vec>* normals) {
  MapFingerprint f;
  f.points = points.size();
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::max());
  Eigen::Vector3f hi = -lo;
  Fnv1a h;
  for (const Vec& p : points) {
    Eigen::Vector3f q = Eigen::Vector3f::Zero();
    q.head<Vec::RowsAtCompileTime>() = p;
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
    h.words(p.data(), Vec::RowsAtCompileTime);
  }
  if (normals) {
    for (const Vec& n : *normals) h.words(n.data(), Vec::RowsAtCompileTime);
  }
  if (points.empty()) lo = hi = Eigen::Vector3f::Zero();
  f.bbox = {lo.x(), lo.y(), lo.z(), hi.x(), hi.y(), hi.z()};
  f.hash = h.h;
  return f;
}

/// Canonical text of every parameter that changes the map features; its hash keys the cache.
inline std::string featureParameterText(const FeatureConfig& c, std::string_view descriptor,
                                        FeatureSpace space) {
  std::ostringstream s;
  s.precision(9);
  const auto& f = c.surface;
  const auto& k = c.keypoints;
  const auto& d = c.descriptor;
  s << "drl-features;descriptor=" << descriptor
    << ";space=" << (space == FeatureSpace::Planar ? "planar" : "spatial") << ";voxel=" << f.voxel
    << ";normal_radius=" << f.normal_radius << ";min_nn=" << f.min_normal_neighbours
    << ";keypoints=" << toString(k.method);
  switch (k.method) {
    case KeypointMethod::All:
      break;
    case KeypointMethod::Uniform:
      s << ";uniform_voxel=" << k.uniform_voxel;
      break;
    case KeypointMethod::Iss3d:
      s << ";iss=" << k.iss_salient_radius << ',' << k.iss_non_max_radius << ',' << k.iss_gamma_21
        << ',' << k.iss_gamma_32 << ',' << k.iss_min_neighbours << ',' << k.iss_planar_min_ratio;
      break;
    case KeypointMethod::Sift3d:
      s << ";sift=" << k.sift_min_scale << ',' << k.sift_octaves << ',' << k.sift_scales_per_octave
        << ',' << k.sift_min_contrast;
      break;
  }
  s << ";radius=" << d.radius << ";sc=" << d.shape_context_min_radius << ','
    << d.shape_context_density_radius;
  return s.str();
}

// --- cache file ------------------------------------------------------------------------------
// Layout (native endianness, float32): header, then per keypoint xyz, normal xyz and the
// descriptor, then an FNV-1a checksum of the payload. The whole file size is known from the
// header, so a truncated or padded file is detected before anything is allocated.

inline constexpr char kCacheMagic[8] = {'D', 'R', 'L', 'F', 'E', 'A', 'T', '\n'};
inline constexpr std::uint32_t kCacheVersion = 1;

struct CacheHeader {
  char magic[8];
  std::uint32_t version;
  std::uint32_t dimension;
  char descriptor[16];
  std::uint64_t parameter_hash;
  std::uint64_t map_points;
  float map_bbox[6];
  std::uint64_t map_hash;
  std::uint64_t keypoints;
  std::uint64_t surface_points;
};
static_assert(std::is_trivially_copyable_v<CacheHeader>);

struct CacheKey {
  std::string descriptor;
  int dimension = 0;
  std::uint64_t parameter_hash = 0;
  MapFingerprint map;
};

enum class CacheRead { Ok, Missing, Stale, Corrupt };

inline CacheRead readFeatureCache(const std::string& path, const CacheKey& key, FeatureSet& out,
                                  std::string& why) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    why = "no cache file";
    return CacheRead::Missing;
  }
  const auto file_size = std::filesystem::file_size(path, ec);
  if (ec) {
    why = "cannot stat: " + ec.message();
    return CacheRead::Corrupt;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    why = "cannot open for reading";
    return CacheRead::Corrupt;
  }
  CacheHeader h{};
  if (file_size < sizeof(CacheHeader) || !in.read(reinterpret_cast<char*>(&h), sizeof h)) {
    why = "shorter than its header (" + std::to_string(file_size) + " bytes)";
    return CacheRead::Corrupt;
  }
  if (std::memcmp(h.magic, kCacheMagic, sizeof kCacheMagic) != 0) {
    why = "not a drl feature cache (bad magic)";
    return CacheRead::Corrupt;
  }
  if (h.version != kCacheVersion) {
    why = "format version " + std::to_string(h.version) + ", expected " +
          std::to_string(kCacheVersion);
    return CacheRead::Stale;
  }
  const std::string name(h.descriptor, strnlen(h.descriptor, sizeof h.descriptor));
  if (name != key.descriptor || static_cast<int>(h.dimension) != key.dimension) {
    why = "descriptor '" + name + "', expected '" + key.descriptor + "'";
    return CacheRead::Stale;
  }
  if (h.parameter_hash != key.parameter_hash) {
    why = "computed with other feature parameters";
    return CacheRead::Stale;
  }
  if (h.map_points != key.map.points || h.map_hash != key.map.hash ||
      std::memcmp(h.map_bbox, key.map.bbox.data(), sizeof h.map_bbox) != 0) {
    why = "computed for another map (" + std::to_string(h.map_points) + " points, this map has " +
          std::to_string(key.map.points) + ")";
    return CacheRead::Stale;
  }
  const std::uint64_t row = 6ull + h.dimension;
  const std::uint64_t max_rows = (file_size - sizeof(CacheHeader)) / (row * sizeof(float));
  if (h.keypoints > max_rows ||
      sizeof(CacheHeader) + h.keypoints * row * sizeof(float) + sizeof(std::uint64_t) !=
          file_size) {
    why = "size " + std::to_string(file_size) + " bytes does not match its " +
          std::to_string(h.keypoints) + " keypoints (truncated or overwritten)";
    return CacheRead::Corrupt;
  }
  std::vector<float> payload(static_cast<std::size_t>(h.keypoints * row));
  std::uint64_t checksum = 0;
  if (!in.read(reinterpret_cast<char*>(payload.data()),
               static_cast<std::streamsize>(payload.size() * sizeof(float))) ||
      !in.read(reinterpret_cast<char*>(&checksum), sizeof checksum)) {
    why = "read error";
    return CacheRead::Corrupt;
  }
  Fnv1a f;
  f.bytes(payload.data(), payload.size() * sizeof(float));
  if (f.h != checksum) {
    why = "checksum mismatch (the data was modified or damaged)";
    return CacheRead::Corrupt;
  }
  if (!std::all_of(payload.begin(), payload.end(), [](float v) { return std::isfinite(v); })) {
    why = "non-finite values";
    return CacheRead::Corrupt;
  }
  out = FeatureSet{};
  out.descriptor = name;
  out.dimension = static_cast<int>(h.dimension);
  out.surface_points = static_cast<std::size_t>(h.surface_points);
  out.points.reserve(static_cast<std::size_t>(h.keypoints));
  out.normals.reserve(static_cast<std::size_t>(h.keypoints));
  out.descriptors.reserve(static_cast<std::size_t>(h.keypoints * h.dimension));
  for (std::size_t i = 0; i < h.keypoints; ++i) {
    const float* r = payload.data() + i * row;
    out.points.emplace_back(r[0], r[1], r[2]);
    out.normals.emplace_back(r[3], r[4], r[5]);
    out.descriptors.insert(out.descriptors.end(), r + 6, r + row);
  }
  return CacheRead::Ok;
}

/// Writes through a temporary file and a rename, so a reader never sees a partial cache.
inline bool writeFeatureCache(const std::string& path, const CacheKey& key, const FeatureSet& set,
                              std::string& why) {
  CacheHeader h{};
  std::memcpy(h.magic, kCacheMagic, sizeof kCacheMagic);
  h.version = kCacheVersion;
  h.dimension = static_cast<std::uint32_t>(set.dimension);
  std::strncpy(h.descriptor, set.descriptor.c_str(), sizeof h.descriptor - 1);
  h.parameter_hash = key.parameter_hash;
  h.map_points = key.map.points;
  std::memcpy(h.map_bbox, key.map.bbox.data(), sizeof h.map_bbox);
  h.map_hash = key.map.hash;
  h.keypoints = set.size();
  h.surface_points = set.surface_points;
  std::vector<float> payload;
  payload.reserve(set.size() * (6 + static_cast<std::size_t>(set.dimension)));
  for (std::size_t i = 0; i < set.size(); ++i) {
    payload.insert(payload.end(), set.points[i].data(), set.points[i].data() + 3);
    payload.insert(payload.end(), set.normals[i].data(), set.normals[i].data() + 3);
    payload.insert(payload.end(), set.descriptor_data(i), set.descriptor_data(i) + set.dimension);
  }
  Fnv1a f;
  f.bytes(payload.data(), payload.size() * sizeof(float));
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) {
      why = "cannot open '" + tmp + "' for writing";
      return false;
    }
    out.write(reinterpret_cast<const char*>(&h), sizeof h);
    out.write(reinterpret_cast<const char*>(payload.data()),
              static_cast<std::streamsize>(payload.size() * sizeof(float)));
    out.write(reinterpret_cast<const char*>(&f.h), sizeof f.h);
    if (!out.flush()) {
      why = "write to '" + tmp + "' failed";
      return false;
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    why = "cannot rename '" + tmp + "' to '" + path + "'";
    return false;
  }
  return true;
}

/// Rigid transform (dst = T * src) from a minimal sample; false when degenerate.
inline bool fitPlanar(const Eigen::Vector3f* src, const Eigen::Vector3f* dst, Pose3& out) {
  const Eigen::Vector2d a = (src[1] - src[0]).head<2>().cast<double>();
  const Eigen::Vector2d b = (dst[1] - dst[0]).head<2>().cast<double>();
  if (a.squaredNorm() < 1e-12 || b.squaredNorm() < 1e-12) return false;
  const double yaw = std::atan2(b.y(), b.x()) - std::atan2(a.y(), a.x());
  const Eigen::Rotation2Dd R(yaw);
  const Eigen::Vector2d cs = 0.5 * (src[0] + src[1]).head<2>().cast<double>();
  const Eigen::Vector2d cd = 0.5 * (dst[0] + dst[1]).head<2>().cast<double>();
  const Eigen::Vector2d t = cd - R * cs;
  out = toPose3(makePose2(t.x(), t.y(), yaw));
  return true;
}

inline bool fitSpatial(const Eigen::Vector3f* src, const Eigen::Vector3f* dst, Pose3& out) {
  Eigen::Matrix3d S, D;
  for (int i = 0; i < 3; ++i) {
    S.col(i) = src[i].cast<double>();
    D.col(i) = dst[i].cast<double>();
  }
  // Collinear samples leave the rotation about their line free.
  const double area = (S.col(1) - S.col(0)).cross(S.col(2) - S.col(0)).norm();
  if (area < 1e-6) return false;
  const Eigen::Matrix4d T = Eigen::umeyama(S, D, false);
  if (!T.allFinite()) return false;
  out.matrix() = T;
  return true;
}

}  // namespace feature_detail

/// The Global stage: FeatureGlobalEstimator<descriptors::Fpfh> by default.
template <FeatureDescriptor Descriptor = descriptors::Fpfh>
class FeatureGlobalEstimator {
 public:
  FeatureGlobalConfig config;

  FeatureGlobalEstimator() = default;
  explicit FeatureGlobalEstimator(FeatureGlobalConfig c) : config(std::move(c)) {}

  /// Map keypoints and descriptors, from the cache file when it matches this map and these
  /// parameters, else computed (and the cache written). Called once per map by the Localizer.
  template <class Map>
  void prepare(const Map& map);

  /// Pose hypotheses of the robot in the map for `source` (robot frame), best first. Prepares
  /// first when the map or the feature parameters changed since the last prepare().
  template <class Map>
  std::vector<PoseHypothesis> estimate(const Map& map,
                                       const std::vector<typename Map::Vec>& source);

  const FeatureCacheReport& cacheReport() const { return cache_report_; }
  const FeatureGlobalStats& lastStats() const { return stats_; }
  /// Map features (empty before prepare()).
  const FeatureSet& mapFeatures() const {
    static const FeatureSet empty;
    return state_ ? state_->features : empty;
  }

 private:
  using Clock = std::chrono::steady_clock;
  static double seconds(Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double>(b - a).count();
  }

  // Immutable once built: copies of the estimator share it.
  struct MapState {
    feature_detail::CacheKey key;
    FeatureSet features;
    DescriptorIndex<Descriptor> index;
  };

  template <class Map>
  static constexpr FeatureSpace spaceOf() {
    return Map::Vec::RowsAtCompileTime == 2 ? FeatureSpace::Planar : FeatureSpace::Spatial;
  }

  template <class Map>
  feature_detail::CacheKey keyOf(const Map& map) const {
    feature_detail::CacheKey k;
    k.descriptor = std::string(Descriptor::kName);
    k.dimension = Descriptor::kDimension;
    feature_detail::Fnv1a h;
    const std::string text =
        feature_detail::featureParameterText(config.features, Descriptor::kName, spaceOf<Map>());
    h.bytes(text.data(), text.size());
    k.parameter_hash = h.h;
    k.map = feature_detail::fingerprint(map.points, map.hasNormals() ? &map.normals : nullptr);
    return k;
  }

  template <class Vec>
  static std::vector<Eigen::Vector3f> lift(const std::vector<Vec>& v) {
    std::vector<Eigen::Vector3f> out;
    out.reserve(v.size());
    for (const Vec& p : v) {
      Eigen::Vector3f q = Eigen::Vector3f::Zero();
      q.head<Vec::RowsAtCompileTime>() = p;
      out.push_back(q);
    }
    return out;
  }

  template <class Map>
  FeatureSet computeMapFeatures(const Map& map) const {
    const std::vector<Eigen::Vector3f> points = lift(map.points);
    std::vector<Eigen::Vector3f> hints;
    NormalOrientation orientation;
    if (map.hasNormals()) {
      hints = lift(map.normals);
      orientation.hints = &hints;
    } else if (!points.empty()) {
      Eigen::Vector3f lo = points.front(), hi = points.front();
      for (const auto& p : points) {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
      }
      orientation.viewpoint = 0.5f * (lo + hi);
    }
    return computeFeatures<Descriptor>(points, spaceOf<Map>(), config.features, orientation);
  }

  void warn(const std::string& message) const {
    if (config.warn) {
      config.warn(message);
    } else {
      std::cerr << "drl: warning: " << message << '\n';
    }
  }

  template <class Map>
  double score(const Map& map, const std::vector<typename Map::Vec>& points, const Pose3& pose,
               std::size_t needed) const;

  std::shared_ptr<const MapState> state_;
  std::string prepared_cache_path_;
  FeatureCacheReport cache_report_;
  FeatureGlobalStats stats_;
};

// ---------------------------------------------------------------------------------------------

template <FeatureDescriptor Descriptor>
template <class Map>
void FeatureGlobalEstimator<Descriptor>::prepare(const Map& map) {
  const auto t0 = Clock::now();
  auto state = std::make_shared<MapState>();
  state->key = keyOf(map);
  FeatureCacheReport report;
  report.path = config.cache_path;
  bool have = false;
  if (config.cache_path.empty()) {
    report.status = FeatureCacheStatus::MemoryOnly;
  } else {
    std::string why;
    switch (feature_detail::readFeatureCache(config.cache_path, state->key, state->features, why)) {
      case feature_detail::CacheRead::Ok:
        report.status = FeatureCacheStatus::Loaded;
        have = true;
        break;
      case feature_detail::CacheRead::Missing:
        report.status = FeatureCacheStatus::Created;
        break;
      case feature_detail::CacheRead::Stale:
        report.status = FeatureCacheStatus::RecomputedStale;
        report.message =
            "feature cache '" + config.cache_path + "' is stale (" + why + "): recomputed";
        break;
      case feature_detail::CacheRead::Corrupt:
        if (config.corrupt_cache == CorruptCachePolicy::Throw) {
          throw Error("feature cache '" + config.cache_path + "' is corrupt (" + why +
                      "): delete it, or set corrupt_cache to recompute");
        }
        report.status = FeatureCacheStatus::RecomputedCorrupt;
        report.message =
            "feature cache '" + config.cache_path + "' is corrupt (" + why + "): recomputed";
        warn(report.message);
        break;
    }
  }
  if (!have) {
    state->features = computeMapFeatures(map);
    if (!config.cache_path.empty()) {
      std::string why;
      report.written =
          feature_detail::writeFeatureCache(config.cache_path, state->key, state->features, why);
      if (!report.written) {
        report.message +=
            (report.message.empty() ? "" : "; ") + ("feature cache not written: " + why);
        warn("feature cache not written: " + why);
      }
    }
  }
  state->index.build(state->features);
  report.keypoints = state->features.size();
  report.seconds = seconds(t0, Clock::now());
  state_ = std::move(state);
  prepared_cache_path_ = config.cache_path;
  cache_report_ = std::move(report);
}

template <FeatureDescriptor Descriptor>
template <class Map>
double FeatureGlobalEstimator<Descriptor>::score(const Map& map,
                                                 const std::vector<typename Map::Vec>& points,
                                                 const Pose3& pose, std::size_t needed) const {
  using Vec = typename Map::Vec;
  constexpr int D = Vec::RowsAtCompileTime;
  const Eigen::Matrix<float, D, D> R = pose.linear().topLeftCorner<D, D>().template cast<float>();
  const Eigen::Matrix<float, D, 1> t = pose.translation().head<D>().template cast<float>();
  const float d2 = config.ransac.inlier_distance * config.ransac.inlier_distance;
  std::size_t inliers = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    // Stop as soon as the remaining points cannot reach the inliers still needed.
    if (inliers + (points.size() - i) < needed) return -1.0;
    const Vec q = R * points[i] + t;
    Nearest nn;
    // A search bounded to the inlier distance prunes most of a kd-tree.
    if constexpr (requires { map.search.nearest(q, 1.0f); }) {
      nn = map.search.nearest(q, config.ransac.inlier_distance);
    } else {
      nn = map.search.nearest(q);
    }
    inliers += nn.found() && nn.squared_distance <= d2;
  }
  return points.empty() ? 0.0 : static_cast<double>(inliers) / static_cast<double>(points.size());
}

template <FeatureDescriptor Descriptor>
template <class Map>
std::vector<PoseHypothesis> FeatureGlobalEstimator<Descriptor>::estimate(
    const Map& map, const std::vector<typename Map::Vec>& source) {
  using Vec = typename Map::Vec;
  constexpr bool kPlanar = Vec::RowsAtCompileTime == 2;
  constexpr int kSample = kPlanar ? 2 : 3;
  const FeatureRansacConfig& rc = config.ransac;
  stats_ = {};
  std::vector<PoseHypothesis> out;
  if (map.empty() || source.empty()) return out;
  {
    const feature_detail::CacheKey key = keyOf(map);
    if (!state_ || key.parameter_hash != state_->key.parameter_hash ||
        !(key.map == state_->key.map) || prepared_cache_path_ != config.cache_path) {
      prepare(map);
    }
  }
  const MapState& ms = *state_;
  if (ms.features.empty()) return out;

  const auto t0 = Clock::now();
  const FeatureSet src =
      computeFeatures<Descriptor>(lift(source), spaceOf<Map>(), config.features, {});
  stats_.source_surface_points = src.surface_points;
  stats_.source_keypoints = src.size();
  const auto t1 = Clock::now();
  stats_.features_time = seconds(t0, t1);
  if (src.size() < static_cast<std::size_t>(kSample)) return out;

  // Correspondences: for source keypoint i, candidates[i * k .. ) the k nearest map keypoints.
  const int k = std::max(1, rc.correspondence_randomness);
  std::vector<int> candidates(src.size() * static_cast<std::size_t>(k), -1);
  std::vector<int> candidate_count(src.size(), 0);
  std::vector<int> usable;  // source keypoints with at least one candidate
  {
    pcl::Indices idx;
    std::vector<float> d2;
    for (std::size_t i = 0; i < src.size(); ++i) {
      const int n = ms.index.nearest(src.descriptor_data(i), k, idx, d2);
      for (int j = 0; j < n; ++j)
        candidates[i * static_cast<std::size_t>(k) + static_cast<std::size_t>(j)] =
            idx[static_cast<std::size_t>(j)];
      candidate_count[i] = n;
      if (n > 0) usable.push_back(static_cast<int>(i));
      stats_.correspondences += static_cast<std::size_t>(n);
    }
  }
  const auto t2 = Clock::now();
  stats_.matching_time = seconds(t1, t2);
  if (usable.size() < static_cast<std::size_t>(kSample)) return out;

  // Scoring points: an even subsample of the source cloud.
  std::vector<Vec> scoring;
  {
    const std::size_t m =
        std::max<std::size_t>(1, std::min<std::size_t>(rc.max_score_points, source.size()));
    scoring.reserve(m);
    for (std::size_t i = 0; i < m; ++i) scoring.push_back(source[i * source.size() / m]);
  }
  const std::size_t min_inliers = static_cast<std::size_t>(
      std::ceil(static_cast<double>(rc.inlier_fraction) * static_cast<double>(scoring.size())));

  auto distinct = [&](const Pose3& a, const Pose3& b) {
    const Pose3 d = a.inverse(Eigen::Isometry) * b;
    return d.translation().norm() > rc.hypothesis_min_translation ||
           rotationAngle(d.linear()) > rc.hypothesis_min_rotation;
  };
  const std::size_t max_h = static_cast<std::size_t>(std::max(1, rc.max_hypotheses));
  // Confidence bound: the probability that one drawn pair (source keypoint, candidate) is
  // consistent with the best pose, averaged over the draws; a minimal sample is all-correct
  // with q^n. Needs ceil(log(1 - confidence) / log(1 - q^n)) samples.
  int required = 0;
  const float consistent_d2 = rc.inlier_distance * rc.inlier_distance;
  auto updateRequired = [&](const Pose3& pose) {
    if (!(rc.confidence > 0.0 && rc.confidence < 1.0)) return;
    const Eigen::Matrix3f R = pose.linear().cast<float>();
    const Eigen::Vector3f t = pose.translation().cast<float>();
    double q = 0.0;
    for (const int i : usable) {
      const Eigen::Vector3f p = R * src.points[static_cast<std::size_t>(i)] + t;
      const int n = candidate_count[static_cast<std::size_t>(i)];
      int consistent = 0;
      for (int j = 0; j < n; ++j) {
        const int m = candidates[static_cast<std::size_t>(i) * static_cast<std::size_t>(k) +
                                 static_cast<std::size_t>(j)];
        consistent +=
            (ms.features.points[static_cast<std::size_t>(m)] - p).squaredNorm() <= consistent_d2;
      }
      q += static_cast<double>(consistent) / n;
    }
    q /= static_cast<double>(usable.size());
    const double p_sample = std::pow(q, kSample);
    if (p_sample <= 0.0) return;
    const double need =
        p_sample >= 1.0 ? 1.0 : std::ceil(std::log(1.0 - rc.confidence) / std::log(1.0 - p_sample));
    required = static_cast<int>(std::min<double>(need, std::numeric_limits<int>::max()));
    stats_.required_iterations = required;
  };
  std::vector<PoseHypothesis> best;  // sorted by score, descending, pairwise distinct

  std::mt19937_64 rng(rc.seed);
  std::uniform_int_distribution<std::size_t> pick_source(0, usable.size() - 1);
  const float min_d2 = rc.min_sample_distance * rc.min_sample_distance;
  const float sim = std::clamp(rc.similarity_threshold, 0.0f, 1.0f);
  const bool check_normals = rc.max_normal_angle < static_cast<float>(std::numbers::pi);
  const float cos_normal = std::cos(rc.max_normal_angle);
  Eigen::Vector3f sp[3], mp[3];
  int si[3], mi[3];
  for (int it = 0; it < rc.max_iterations; ++it) {
    if (rc.max_time > 0.0 && (it & 255) == 0 && seconds(t2, Clock::now()) > rc.max_time) break;
    if (required > 0 && it >= std::max(required, rc.min_iterations)) break;
    ++stats_.iterations;
    // Sample distinct, well-separated source keypoints, then one candidate each.
    bool ok = true;
    for (int s = 0; s < kSample && ok; ++s) {
      si[s] = usable[pick_source(rng)];
      sp[s] = src.points[static_cast<std::size_t>(si[s])];
      for (int r = 0; r < s && ok; ++r)
        ok = si[r] != si[s] && (sp[r] - sp[s]).squaredNorm() >= min_d2;
      std::uniform_int_distribution<int> pick_candidate(
          0, candidate_count[static_cast<std::size_t>(si[s])] - 1);
      mi[s] = candidates[static_cast<std::size_t>(si[s]) * static_cast<std::size_t>(k) +
                         static_cast<std::size_t>(pick_candidate(rng))];
      mp[s] = ms.features.points[static_cast<std::size_t>(mi[s])];
    }
    // Pre-rejection (Buch et al. 2013): polygon edge lengths must agree.
    for (int a = 0; a < kSample && ok; ++a) {
      for (int b = a + 1; b < kSample && ok; ++b) {
        const float ls = (sp[a] - sp[b]).norm(), lm = (mp[a] - mp[b]).norm();
        ok = std::min(ls, lm) >= sim * std::max(ls, lm);
      }
    }
    Pose3 pose = Pose3::Identity();
    if (ok)
      ok = kPlanar ? feature_detail::fitPlanar(sp, mp, pose)
                   : feature_detail::fitSpatial(sp, mp, pose);
    if (ok && check_normals) {
      const Eigen::Matrix3f R = pose.linear().cast<float>();
      for (int s = 0; s < kSample && ok; ++s) {
        ok = (R * src.normals[static_cast<std::size_t>(si[s])])
                 .dot(ms.features.normals[static_cast<std::size_t>(mi[s])]) >= cos_normal;
      }
    }
    if (!ok) {
      ++stats_.prerejected;
      continue;
    }
    // Only a hypothesis that can enter the list is worth scoring to the end.
    std::size_t needed = min_inliers;
    if (best.size() == max_h) {
      // Strictly more inliers than the worst kept (rounded: score is inliers / points).
      const auto worst = static_cast<std::size_t>(
          std::llround(best.back().score * static_cast<double>(scoring.size())));
      needed = std::max(needed, worst + 1);
    }
    ++stats_.scored;
    const double sc = score(map, scoring, pose, needed);
    if (sc < 0.0 || sc * static_cast<double>(scoring.size()) < static_cast<double>(needed) - 0.5)
      continue;
    // Keep the list distinct: a better hypothesis replaces the ones it is close to.
    bool dominated = false;
    for (const auto& h : best) {
      if (!distinct(h.pose, pose) && h.score >= sc) {
        dominated = true;
        break;
      }
    }
    if (dominated) continue;
    std::erase_if(best, [&](const PoseHypothesis& h) { return !distinct(h.pose, pose); });
    const auto at = std::find_if(best.begin(), best.end(),
                                 [&](const PoseHypothesis& h) { return h.score < sc; });
    const bool new_best = at == best.begin();
    best.insert(at, PoseHypothesis{pose, sc});
    if (new_best) updateRequired(pose);
    if (best.size() > max_h) best.pop_back();
  }
  stats_.ransac_time = seconds(t2, Clock::now());
  stats_.hypotheses = best.size();
  for (auto& h : best) h.pose = kPlanar ? toPose3(toPose2(h.pose)) : orthonormalized(h.pose);
  return best;
}

}  // namespace drl
