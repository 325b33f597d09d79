#pragma once
// The on-disk cache of map features (drl/adapters/pcl_feature_global.hpp): the key (descriptor,
// the feature parameters and the map's content) and the sections it keeps in drl's cache file
// (drl/io/cache_file.hpp: checksum, bounded sections, atomic write).

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "drl/adapters/pcl_feature_types.hpp"
#include "drl/core/error.hpp"
#include "drl/io/cache_file.hpp"

namespace drl {

namespace feature_detail {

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

/// What the map features were computed from: the descriptor, the canonical parameter text and
/// the map's points and normals. O(map) to compute: only prepare() does, estimate() compares
/// the O(1) detail::MapKey (drl/registration/map_key.hpp) instead.
template <class Vec>
std::uint64_t featureCacheKey(std::string_view descriptor, int dimension,
                              const std::string& parameter_text, const std::vector<Vec>& points,
                              const std::vector<Vec>* normals) {
  CacheHash h;
  h.text(descriptor);
  h.value(dimension);
  h.text(parameter_text);
  h.array(points);
  if (normals) h.array(*normals);
  return h.digest();
}

// Bump the version whenever the feature computation or the sections change.
inline constexpr std::string_view kFeatureCacheKind = "drl map features v2";

/// The features from the cache at `path` when it holds those for `key` (`out` untouched
/// otherwise); the reason goes to `why`.
inline CacheRead readFeatureCache(const std::string& path, std::uint64_t key,
                                  std::string_view descriptor, int dimension, FeatureSet& out,
                                  std::string& why) {
  CacheReader r;
  const CacheRead opened = r.open(path, kFeatureCacheKind, key);
  if (opened != CacheRead::Ok) {
    why = r.why();
    return opened;
  }
  FeatureSet set;
  set.descriptor = std::string(descriptor);
  set.dimension = dimension;
  std::uint64_t surface_points = 0;
  if (!(r.array(set.points) && r.array(set.normals) && r.array(set.descriptors) &&
        r.value(surface_points) && r.finish())) {
    why = r.why();
    return CacheRead::Corrupt;
  }
  const auto finite = [](const auto& v) { return v.allFinite(); };
  if (set.normals.size() != set.points.size() ||
      set.descriptors.size() != set.points.size() * static_cast<std::size_t>(dimension)) {
    why = "its keypoints, normals and descriptors do not match in number";
    return CacheRead::Corrupt;
  }
  if (!std::all_of(set.points.begin(), set.points.end(), finite) ||
      !std::all_of(set.normals.begin(), set.normals.end(), finite) ||
      !std::all_of(set.descriptors.begin(), set.descriptors.end(),
                   [](float v) { return std::isfinite(v); })) {
    why = "non-finite values";
    return CacheRead::Corrupt;
  }
  set.surface_points = static_cast<std::size_t>(surface_points);
  out = std::move(set);
  return CacheRead::Ok;
}

/// Writes the features through a temporary file and a rename, so a reader never sees a partial
/// cache; false with the reason in `why` when it could not be written.
inline bool writeFeatureCache(const std::string& path, std::uint64_t key, const FeatureSet& set,
                              std::string& why) {
  try {
    CacheWriter w(kFeatureCacheKind, key);
    w.array(set.points);
    w.array(set.normals);
    w.array(set.descriptors);
    w.value(static_cast<std::uint64_t>(set.surface_points));
    w.write(path);
    return true;
  } catch (const Error& e) {
    why = e.what();
    return false;
  }
}

}  // namespace feature_detail

}  // namespace drl
