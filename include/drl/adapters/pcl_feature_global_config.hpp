#pragma once
// Parameters, cache report and statistics of the feature-based global estimator
// (drl/adapters/pcl_feature_global.hpp).

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>

#include "drl/adapters/pcl_feature_types.hpp"
#include "drl/core/enum_names.hpp"
#include "drl/core/pose.hpp"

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

inline constexpr EnumName<FeatureCacheStatus> kFeatureCacheStatusNames[] = {
    {FeatureCacheStatus::NotPrepared, "not_prepared"},
    {FeatureCacheStatus::MemoryOnly, "memory_only"},
    {FeatureCacheStatus::Loaded, "loaded"},
    {FeatureCacheStatus::Created, "created"},
    {FeatureCacheStatus::RecomputedStale, "recomputed_stale"},
    {FeatureCacheStatus::RecomputedCorrupt, "recomputed_corrupt"}};

inline const char* toString(FeatureCacheStatus s) {
  return enumName(s, kFeatureCacheStatusNames, "?");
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

}  // namespace drl
