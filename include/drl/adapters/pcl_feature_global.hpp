#pragma once
// Feature-based global localization for the Localizer's Global slot (paper section 2.3):
// keypoints and descriptors on the map (computed once, cached in a file next to the map) and
// on the sensor cloud, descriptor matching through a kd-tree, then RANSAC with pre-rejection
// (Buch, Kraft, Kamarainen, Petersen and Krueger, "Pose estimation using local structure-
// specific shape and appearance context", ICRA 2013 - PCL's SampleConsensusPrerejective)
// returning several distinct pose hypotheses with scores.
//
// The RANSAC (drl/adapters/pcl_feature_ransac.hpp) is drl's rather than with
// pcl::SampleConsensusPrerejective because:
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
//
// The map features are prepared once per map: estimate() re-prepares when the feature
// parameters or the map changed, the map judged in O(1) by detail::MapKey (the revision of its
// search structure, drl/registration/map_key.hpp); the content hash keying the cache file
// (drl/adapters/pcl_feature_cache.hpp) is computed by prepare() only.

#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <iostream>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "drl/adapters/pcl_descriptor_index.hpp"
#include "drl/adapters/pcl_descriptors.hpp"
#include "drl/adapters/pcl_feature_cache.hpp"
#include "drl/adapters/pcl_feature_global_config.hpp"
#include "drl/adapters/pcl_feature_ransac.hpp"
#include "drl/adapters/pcl_feature_types.hpp"
#include "drl/core/configured.hpp"
#include "drl/core/error.hpp"
#include "drl/core/pose.hpp"
#include "drl/core/pose_hypothesis.hpp"
#include "drl/registration/map_key.hpp"
#include "drl/search/nearest.hpp"

namespace drl {

/// The Global stage: FeatureGlobalEstimator<descriptors::Fpfh> by default.
template <FeatureDescriptor Descriptor = descriptors::Fpfh>
class FeatureGlobalEstimator : public Configured<FeatureGlobalConfig> {
 public:
  using Configured<FeatureGlobalConfig>::Configured;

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
    std::uint64_t key = 0;             // of the cache file (descriptor, parameters, map content)
    std::uint64_t parameter_hash = 0;  // of the feature parameters alone, checked by estimate()
    detail::MapKey map;                // O(1) identity of the map, checked by estimate()
    FeatureSet features;
    DescriptorIndex<Descriptor> index;
  };

  template <class Map>
  static constexpr FeatureSpace spaceOf() {
    return Map::Vec::RowsAtCompileTime == 2 ? FeatureSpace::Planar : FeatureSpace::Spatial;
  }

  /// The feature parameters' hash: estimate() compares it to see whether prepare() is due.
  template <class Map>
  std::uint64_t parameterHash() const {
    CacheHash h;
    h.text(
        feature_detail::featureParameterText(config.features, Descriptor::kName, spaceOf<Map>()));
    return h.digest();
  }

  /// The cache file's key: O(map) for the content hash, so only prepare() computes it.
  template <class Map>
  std::uint64_t cacheKeyOf(const Map& map) const {
    return feature_detail::featureCacheKey(
        Descriptor::kName, Descriptor::kDimension,
        feature_detail::featureParameterText(config.features, Descriptor::kName, spaceOf<Map>()),
        map.points, map.hasNormals() ? &map.normals : nullptr);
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
  state->key = cacheKeyOf(map);
  state->parameter_hash = parameterHash<Map>();
  state->map = detail::MapKey::of(map);
  FeatureCacheReport report;
  report.path = config.cache_path;
  bool have = false;
  if (config.cache_path.empty()) {
    report.status = FeatureCacheStatus::MemoryOnly;
  } else {
    std::string why;
    switch (feature_detail::readFeatureCache(config.cache_path, state->key, Descriptor::kName,
                                             Descriptor::kDimension, state->features, why)) {
      case CacheRead::Ok:
        report.status = FeatureCacheStatus::Loaded;
        have = true;
        break;
      case CacheRead::Missing:
        report.status = FeatureCacheStatus::Created;
        break;
      case CacheRead::Stale:
        report.status = FeatureCacheStatus::RecomputedStale;
        report.message =
            "feature cache '" + config.cache_path + "' is stale (" + why + "): recomputed";
        break;
      case CacheRead::Corrupt:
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
  constexpr int kSample = kPlanar ? 2 : 3;  // minimal sample (pcl_feature_ransac.hpp)
  const FeatureRansacConfig& rc = config.ransac;
  stats_ = {};
  std::vector<PoseHypothesis> out;
  if (map.empty() || source.empty()) return out;
  // O(1) in the map: its revision and samples (detail::MapKey), not its content.
  if (!state_ || parameterHash<Map>() != state_->parameter_hash || !state_->map.matches(map) ||
      prepared_cache_path_ != config.cache_path) {
    prepare(map);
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
  feature_detail::FeatureMatches matches;
  const int k = matches.k = std::max(1, rc.correspondence_randomness);
  std::vector<int>& candidates = matches.candidates;
  std::vector<int>& candidate_count = matches.count;
  std::vector<int>& usable = matches.usable;  // source keypoints with at least one candidate
  candidates.assign(src.size() * static_cast<std::size_t>(k), -1);
  candidate_count.assign(src.size(), 0);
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

  std::vector<PoseHypothesis> best = feature_detail::ransacHypotheses<kPlanar>(
      rc, src, ms.features, matches, scoring.size(), min_inliers,
      [&](const Pose3& pose, std::size_t needed) { return score(map, scoring, pose, needed); },
      stats_, t2);
  stats_.ransac_time = seconds(t2, Clock::now());
  stats_.hypotheses = best.size();
  for (auto& h : best) h.pose = kPlanar ? toPose3(toPose2(h.pose)) : orthonormalized(h.pose);
  return best;
}

}  // namespace drl
