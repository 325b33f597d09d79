#pragma once
// The data of drl's local 3D features through PCL (paper section 2.3): parameters, the feature
// surface, the flat keypoint + descriptor set and small helpers shared by the feature headers.
// Each job has its own header, so a translation unit pays only for the PCL code it uses:
//   drl/adapters/pcl_feature_surface.hpp    the surface (voxel centroids, oriented PCA normals)
//   drl/adapters/pcl_keypoints.hpp          keypoints on it
//   drl/adapters/pcl_descriptors.hpp        descriptors at the keypoints (six tags)
//   drl/adapters/pcl_descriptor_index.hpp   a kd-tree over descriptors for matching
//
// Local 3D features through PCL for feature-based global localization (paper section 2.3):
// a feature surface (voxel-downsampled points with oriented PCA normals and curvature),
// keypoints on it and descriptors at the keypoints.
//
//  - Keypoints (runtime enum KeypointMethod): every surface point, a uniform voxel subset,
//    ISS 3D (Zhong, "Intrinsic shape signatures", ICCV workshops 2009) or SIFT 3D (Lowe's
//    difference of Gaussians in scale space, PCL's 3D version) on the curvature field.
//  - Descriptors (compile-time tag types in drl::descriptors): FPFH (Rusu et al., "Fast
//    Point Feature Histograms for 3D registration", ICRA 2009), PFH (Rusu et al. 2008), SHOT
//    (Tombari et al. 2010), 3D shape context (Frome et al. 2004), unique shape context
//    (Tombari et al. 2010) and ESF (Wohlkinger and Vincze 2011) on each keypoint's
//    neighbourhood.
//
// Why tags for descriptors and an enum for keypoints: every descriptor has its own PCL
// signature type (33 to 1980 floats, some with a reference frame), and that type flows into
// the descriptor kd-tree and the estimator; an enum would instantiate all six estimators
// and kd-trees in every translation unit (the PCL feature headers already cost tens of
// seconds per TU) and still need a type switch at every use. Keypoints only produce indices
// into the surface, so a runtime choice costs nothing and can come from a parameter file.
//
// The keypoint and descriptor headers include PCL's keypoint and feature headers: include them
// (or pcl_feature_global.hpp) from few translation units. They need pcl_features,
// pcl_keypoints, pcl_filters (SIFT's voxel grid), pcl_search and pcl_kdtree.
//
// 2D data: planar points are lifted to z = 0 (FeatureSpace::Planar), normals and curvature
// then come from a 2D PCA, because a 3D PCA of coplanar points returns the plane's normal
// (z) for every point. Descriptors built on in-plane normals lose the angle that measures
// out-of-plane rotation (FPFH's alpha is always 0), the rest stays informative.

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <compare>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "drl/core/enum_names.hpp"

namespace drl {

/// How points are interpreted: Planar = 2D points lifted to z = 0 with in-plane normals.
enum class FeatureSpace { Planar, Spatial };

enum class KeypointMethod {
  All,      // every surface point (dense; the most robust, the slowest to match)
  Uniform,  // the surface point nearest the centroid of each uniform_voxel cell
  Iss3d,    // Zhong 2009: salient points by the eigenvalue ratios of the scatter matrix
  Sift3d,   // difference of Gaussians on the curvature field (pcl::SIFTKeypoint)
};

inline constexpr EnumName<KeypointMethod> kKeypointMethodNames[] = {
    {KeypointMethod::All, "all"},
    {KeypointMethod::Uniform, "uniform"},
    {KeypointMethod::Iss3d, "iss3d"},
    {KeypointMethod::Sift3d, "sift3d"}};

inline const char* toString(KeypointMethod m) { return enumName(m, kKeypointMethodNames, "?"); }

struct SurfaceConfig {
  float voxel = 0.05f;          // m, leaf of the feature surface (<= 0 keeps every point)
  float normal_radius = 0.15f;  // m, PCA neighbourhood for normals and curvature
  std::uint32_t min_normal_neighbours = 3;  // points with fewer neighbours are dropped
};

struct KeypointConfig {
  KeypointMethod method = KeypointMethod::All;
  float uniform_voxel = 0.2f;  // m (Uniform)
  // ISS 3D (Zhong 2009): a point is salient when lambda2/lambda1 < gamma_21 and
  // lambda3/lambda2 < gamma_32; non-maximum suppression on lambda3 within non_max_radius.
  float iss_salient_radius = 0.5f;  // m
  float iss_non_max_radius = 0.3f;  // m
  double iss_gamma_21 = 0.975;
  double iss_gamma_32 = 0.975;
  int iss_min_neighbours = 5;
  /// Planar space only: the smallest eigenvalue ratio lambda2/lambda1 of a keypoint. PCL's
  /// ISS cannot run on lifted 2D points (lambda3 is 0 everywhere, no point passes), so the
  /// same criterion is evaluated on the 2D scatter, where straight walls have lambda2 ~ 0.
  double iss_planar_min_ratio = 0.05;
  // SIFT 3D on the curvature field: scales min_scale * 2^(octave + s / scales_per_octave).
  float sift_min_scale = 0.1f;  // m
  int sift_octaves = 4;
  int sift_scales_per_octave = 3;
  float sift_min_contrast = 0.0005f;  // of the curvature difference of Gaussians
};

struct DescriptorConfig {
  float radius = 1.5f;  // m, support radius of every descriptor
  // 3D shape context / unique shape context: innermost shell and local density radius.
  float shape_context_min_radius = 0.1f;      // m
  float shape_context_density_radius = 0.2f;  // m
};

struct FeatureConfig {
  SurfaceConfig surface;
  KeypointConfig keypoints;
  DescriptorConfig descriptor;
};

/// Normal orientation: normals of sensor clouds point towards the sensor (viewpoint); map
/// normals follow hints (one per input point, e.g. the grid map's normals towards free
/// space). Consistent orientation matters: FPFH/PFH/SHOT change when a normal flips.
struct NormalOrientation {
  const std::vector<Eigen::Vector3f>* hints = nullptr;  // null: orient towards viewpoint
  Eigen::Vector3f viewpoint = Eigen::Vector3f::Zero();
};

/// The cloud features are computed on, with one search structure shared by the keypoint
/// detectors and the descriptor estimators.
struct FeatureSurface {
  pcl::PointCloud<pcl::PointNormal>::Ptr cloud{new pcl::PointCloud<pcl::PointNormal>};
  pcl::search::KdTree<pcl::PointNormal>::Ptr search{
      new pcl::search::KdTree<pcl::PointNormal>(false)};
  std::size_t size() const { return cloud->size(); }
};

/// Keypoints with their descriptors, stored flat (row-major, `dimension` floats per keypoint)
/// so that caches and matching do not depend on PCL's signature types.
struct FeatureSet {
  std::string descriptor;  // descriptor name, e.g. "fpfh"
  int dimension = 0;
  std::vector<Eigen::Vector3f> points;
  std::vector<Eigen::Vector3f> normals;
  std::vector<float> descriptors;
  std::size_t surface_points = 0;  // size of the surface they were computed on

  std::size_t size() const { return points.size(); }
  bool empty() const { return points.empty(); }
  const float* descriptor_data(std::size_t i) const {
    return descriptors.data() + i * static_cast<std::size_t>(dimension);
  }
};

// --- surface ---------------------------------------------------------------------------------

namespace feature_detail {

struct VoxelKey {
  std::int64_t x, y, z;
  auto operator<=>(const VoxelKey&) const = default;
};

inline VoxelKey voxelOf(const Eigen::Vector3f& p, float leaf) {
  return {static_cast<std::int64_t>(std::floor(p.x() / leaf)),
          static_cast<std::int64_t>(std::floor(p.y() / leaf)),
          static_cast<std::int64_t>(std::floor(p.z() / leaf))};
}

/// Groups point indices by voxel, in a deterministic (sorted key) order.
inline std::vector<std::vector<int>> groupByVoxel(const std::vector<Eigen::Vector3f>& points,
                                                  float leaf) {
  std::vector<std::pair<VoxelKey, int>> keyed;
  keyed.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (points[i].allFinite()) keyed.emplace_back(voxelOf(points[i], leaf), static_cast<int>(i));
  }
  std::sort(keyed.begin(), keyed.end());
  std::vector<std::vector<int>> groups;
  for (std::size_t i = 0; i < keyed.size(); ++i) {
    if (i == 0 || keyed[i].first != keyed[i - 1].first) groups.emplace_back();
    groups.back().push_back(keyed[i].second);
  }
  return groups;
}

}  // namespace feature_detail

}  // namespace drl
