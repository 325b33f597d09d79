#pragma once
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
// This is the one header that includes PCL's feature and keypoint headers: include it (or
// pcl_feature_global.hpp) from few translation units. It needs pcl_features, pcl_keypoints,
// pcl_filters (SIFT's voxel grid), pcl_search and pcl_kdtree.
//
// 2D data: planar points are lifted to z = 0 (FeatureSpace::Planar), normals and curvature
// then come from a 2D PCA, because a 3D PCA of coplanar points returns the plane's normal
// (z) for every point. Descriptors built on in-plane normals lose the angle that measures
// out-of-plane rotation (FPFH's alpha is always 0), the rest stays informative.

#include <pcl/console/print.h>
#include <pcl/features/3dsc.h>
#include <pcl/features/esf.h>
#include <pcl/features/fpfh.h>
#include <pcl/features/pfh.h>
#include <pcl/features/shot.h>
#include <pcl/features/usc.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/keypoints/iss_3d.h>
#include <pcl/keypoints/sift_keypoint.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <limits>
#include <memory>
#include <numeric>
#include <string>
#include <string_view>
#include <tuple>
#include <vector>

#include "drl/core/error.hpp"

namespace drl {

/// How points are interpreted: Planar = 2D points lifted to z = 0 with in-plane normals.
enum class FeatureSpace { Planar, Spatial };

enum class KeypointMethod {
  All,      // every surface point (dense; the most robust, the slowest to match)
  Uniform,  // the surface point nearest the centroid of each uniform_voxel cell
  Iss3d,    // Zhong 2009: salient points by the eigenvalue ratios of the scatter matrix
  Sift3d,   // difference of Gaussians on the curvature field (pcl::SIFTKeypoint)
};

inline const char* toString(KeypointMethod m) {
  switch (m) {
    case KeypointMethod::All:
      return "all";
    case KeypointMethod::Uniform:
      return "uniform";
    case KeypointMethod::Iss3d:
      return "iss3d";
    case KeypointMethod::Sift3d:
      return "sift3d";
  }
  return "?";
}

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

/// Silences PCL's console while features are computed: SHOT reports every point whose local
/// reference frame is undefined (all of them on some lifted 2D data); those keypoints are
/// dropped from the result anyway.
class PclFeatureQuietScope {
 public:
  PclFeatureQuietScope() : previous_(pcl::console::getVerbosityLevel()) {
    pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  }
  ~PclFeatureQuietScope() { pcl::console::setVerbosityLevel(previous_); }
  PclFeatureQuietScope(const PclFeatureQuietScope&) = delete;
  PclFeatureQuietScope& operator=(const PclFeatureQuietScope&) = delete;

 private:
  pcl::console::VERBOSITY_LEVEL previous_;
};

}  // namespace feature_detail

/// Voxel-downsamples `points` (centroids), estimates PCA normals and curvature
/// (lambda_min / sum lambda, 2D PCA in the Planar space) and orients the normals. Points
/// without enough neighbours for a normal are dropped: they would only yield undefined
/// descriptors.
inline FeatureSurface makeFeatureSurface(const std::vector<Eigen::Vector3f>& points,
                                         FeatureSpace space, const SurfaceConfig& config,
                                         const NormalOrientation& orientation = {}) {
  if (!(config.normal_radius > 0.0f)) throw Error("feature surface: normal_radius must be > 0");
  const bool with_hints = orientation.hints && orientation.hints->size() == points.size();
  std::vector<Eigen::Vector3f> centres;
  std::vector<Eigen::Vector3f> hints;
  if (config.voxel > 0.0f) {
    for (const auto& group : feature_detail::groupByVoxel(points, config.voxel)) {
      Eigen::Vector3f c = Eigen::Vector3f::Zero(), h = Eigen::Vector3f::Zero();
      for (int i : group) {
        c += points[static_cast<std::size_t>(i)];
        if (with_hints) h += (*orientation.hints)[static_cast<std::size_t>(i)];
      }
      centres.push_back(c / static_cast<float>(group.size()));
      hints.push_back(h);
    }
  } else {
    for (std::size_t i = 0; i < points.size(); ++i) {
      if (!points[i].allFinite()) continue;
      centres.push_back(points[i]);
      hints.push_back(with_hints ? (*orientation.hints)[i] : Eigen::Vector3f::Zero());
    }
  }
  if (space == FeatureSpace::Planar) {
    for (auto& c : centres) c.z() = 0.0f;
  }

  pcl::PointCloud<pcl::PointXYZ>::Ptr xyz(new pcl::PointCloud<pcl::PointXYZ>);
  xyz->reserve(centres.size());
  for (const auto& c : centres) xyz->push_back(pcl::PointXYZ(c.x(), c.y(), c.z()));
  FeatureSurface surface;
  if (xyz->empty()) return surface;
  pcl::KdTreeFLANN<pcl::PointXYZ> tree(false);  // unsorted: order does not matter for PCA
  tree.setInputCloud(xyz);

  pcl::Indices nn;
  std::vector<float> d2;
  surface.cloud->reserve(centres.size());
  for (std::size_t i = 0; i < centres.size(); ++i) {
    const int found = tree.radiusSearch((*xyz)[i], config.normal_radius, nn, d2);
    if (found < static_cast<int>(std::max<std::uint32_t>(config.min_normal_neighbours, 2)))
      continue;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (int j : nn) mean += centres[static_cast<std::size_t>(j)].cast<double>();
    mean /= found;
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (int j : nn) {
      const Eigen::Vector3d d = centres[static_cast<std::size_t>(j)].cast<double>() - mean;
      cov += d * d.transpose();
    }
    cov /= found;
    Eigen::Vector3d normal;
    double curvature;
    if (space == FeatureSpace::Planar) {
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(cov.topLeftCorner<2, 2>());
      const Eigen::Vector2d ev = es.eigenvalues();
      normal << es.eigenvectors().col(0), 0.0;
      curvature = ev.sum() > 0.0 ? ev(0) / ev.sum() : 0.0;
    } else {
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
      const Eigen::Vector3d ev = es.eigenvalues();
      normal = es.eigenvectors().col(0);
      curvature = ev.sum() > 0.0 ? ev(0) / ev.sum() : 0.0;
    }
    if (!normal.allFinite()) continue;
    const Eigen::Vector3d& p = centres[i].cast<double>();
    const Eigen::Vector3d towards = with_hints
                                        ? hints[i].cast<double>()
                                        : Eigen::Vector3d(orientation.viewpoint.cast<double>() - p);
    if (normal.dot(towards) < 0.0) normal = -normal;
    pcl::PointNormal q;
    q.x = static_cast<float>(p.x());
    q.y = static_cast<float>(p.y());
    q.z = static_cast<float>(p.z());
    q.normal_x = static_cast<float>(normal.x());
    q.normal_y = static_cast<float>(normal.y());
    q.normal_z = static_cast<float>(normal.z());
    q.curvature = static_cast<float>(curvature);
    surface.cloud->push_back(q);
  }
  if (!surface.cloud->empty()) surface.search->setInputCloud(surface.cloud);
  return surface;
}

// --- keypoints -------------------------------------------------------------------------------

namespace feature_detail {

/// Zhong's ISS criterion on the 2D scatter matrix (see KeypointConfig::iss_planar_min_ratio).
inline pcl::Indices planarIss(const FeatureSurface& surface, const KeypointConfig& c) {
  const auto& cloud = *surface.cloud;
  std::vector<double> saliency(cloud.size(), -1.0);
  pcl::Indices nn;
  std::vector<float> d2;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const int n = surface.search->radiusSearch(cloud[i], c.iss_salient_radius, nn, d2);
    if (n < std::max(c.iss_min_neighbours, 3)) continue;
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (int j : nn)
      mean += Eigen::Vector2d(cloud[static_cast<std::size_t>(j)].x,
                              cloud[static_cast<std::size_t>(j)].y);
    mean /= n;
    Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
    for (int j : nn) {
      const Eigen::Vector2d d = Eigen::Vector2d(cloud[static_cast<std::size_t>(j)].x,
                                                cloud[static_cast<std::size_t>(j)].y) -
                                mean;
      cov += d * d.transpose();
    }
    const Eigen::Vector2d ev =
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(cov / n).eigenvalues();
    if (!(ev(1) > 0.0)) continue;
    const double ratio = ev(0) / ev(1);
    if (ratio >= c.iss_planar_min_ratio && ratio < c.iss_gamma_21) saliency[i] = ev(0);
  }
  pcl::Indices out;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (saliency[i] < 0.0) continue;
    surface.search->radiusSearch(cloud[i], c.iss_non_max_radius, nn, d2);
    bool is_max = true;
    for (int j : nn) {
      const double sj = saliency[static_cast<std::size_t>(j)];
      // Ties go to the lower index so that exactly one of equal neighbours survives.
      if (sj > saliency[i] || (sj == saliency[i] && static_cast<std::size_t>(j) < i)) {
        is_max = false;
        break;
      }
    }
    if (is_max) out.push_back(static_cast<int>(i));
  }
  return out;
}

}  // namespace feature_detail

/// Keypoint indices into the surface (sorted, unique). `space` selects the planar ISS.
inline pcl::Indices detectKeypoints(const FeatureSurface& surface, const KeypointConfig& config,
                                    FeatureSpace space = FeatureSpace::Spatial) {
  feature_detail::PclFeatureQuietScope quiet;
  pcl::Indices out;
  const auto& cloud = *surface.cloud;
  if (cloud.empty()) return out;
  switch (config.method) {
    case KeypointMethod::All: {
      out.resize(cloud.size());
      std::iota(out.begin(), out.end(), 0);
      return out;
    }
    case KeypointMethod::Uniform: {
      if (!(config.uniform_voxel > 0.0f)) throw Error("keypoints: uniform_voxel must be > 0");
      std::vector<Eigen::Vector3f> pts;
      pts.reserve(cloud.size());
      for (const auto& p : cloud) pts.emplace_back(p.x, p.y, p.z);
      for (const auto& group : feature_detail::groupByVoxel(pts, config.uniform_voxel)) {
        Eigen::Vector3f c = Eigen::Vector3f::Zero();
        for (int i : group) c += pts[static_cast<std::size_t>(i)];
        c /= static_cast<float>(group.size());
        int best = group.front();
        for (int i : group) {
          if ((pts[static_cast<std::size_t>(i)] - c).squaredNorm() <
              (pts[static_cast<std::size_t>(best)] - c).squaredNorm()) {
            best = i;
          }
        }
        out.push_back(best);
      }
      break;
    }
    case KeypointMethod::Iss3d: {
      if (space == FeatureSpace::Planar) {
        out = feature_detail::planarIss(surface, config);
        break;
      }
      pcl::ISSKeypoint3D<pcl::PointNormal, pcl::PointNormal, pcl::PointNormal> iss;
      iss.setSearchMethod(surface.search);
      iss.setSalientRadius(config.iss_salient_radius);
      iss.setNonMaxRadius(config.iss_non_max_radius);
      iss.setThreshold21(config.iss_gamma_21);
      iss.setThreshold32(config.iss_gamma_32);
      iss.setMinNeighbors(config.iss_min_neighbours);
      iss.setNumberOfThreads(1);  // deterministic and within the pipeline's core budget
      iss.setInputCloud(surface.cloud);
      pcl::PointCloud<pcl::PointNormal> keypoints;
      iss.compute(keypoints);
      if (const auto idx = iss.getKeypointsIndices()) out = idx->indices;
      break;
    }
    case KeypointMethod::Sift3d: {
      pcl::SIFTKeypoint<pcl::PointNormal, pcl::PointWithScale> sift;
      sift.setSearchMethod(surface.search);
      sift.setScales(config.sift_min_scale, config.sift_octaves, config.sift_scales_per_octave);
      sift.setMinimumContrast(config.sift_min_contrast);
      sift.setInputCloud(surface.cloud);
      pcl::PointCloud<pcl::PointWithScale> keypoints;
      sift.compute(keypoints);
      // SIFT reports positions on its downsampled scale space: snap each to the surface.
      pcl::Indices nn(1);
      std::vector<float> d2(1);
      for (const auto& k : keypoints) {
        pcl::PointNormal q;
        q.x = k.x;
        q.y = k.y;
        q.z = k.z;
        if (surface.search->nearestKSearch(q, 1, nn, d2) == 1) out.push_back(nn[0]);
      }
      break;
    }
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

// --- descriptors -----------------------------------------------------------------------------

namespace descriptors {

namespace feature_detail {
template <class Estimator>
void setCommon(Estimator& est, const FeatureSurface& surface, const pcl::Indices& keypoints,
               const DescriptorConfig& c) {
  est.setInputCloud(surface.cloud);
  est.setIndices(pcl::IndicesPtr(new pcl::Indices(keypoints)));
  est.setSearchMethod(surface.search);
  est.setRadiusSearch(c.radius);
}
}  // namespace feature_detail

/// Fast Point Feature Histograms (Rusu et al. 2009): 3 x 11 bins of the Darboux-frame angles
/// to the neighbours, re-weighted with the neighbours' own simplified histograms. O(k) per
/// point; the descriptor DRL uses.
struct Fpfh {
  using Signature = pcl::FPFHSignature33;
  static constexpr int kDimension = 33;
  static constexpr std::string_view kName = "fpfh";
  static const float* values(const Signature& s) { return s.histogram; }
  static float* values(Signature& s) { return s.histogram; }
  static void compute(const FeatureSurface& surface, const pcl::Indices& keypoints,
                      const DescriptorConfig& c, pcl::PointCloud<Signature>& out) {
    pcl::FPFHEstimation<pcl::PointNormal, pcl::PointNormal, Signature> est;
    feature_detail::setCommon(est, surface, keypoints, c);
    est.setInputNormals(surface.cloud);
    est.compute(out);
  }
};

/// Point Feature Histograms (Rusu et al. 2008): 5^3 bins over every pair of neighbours,
/// O(k^2) per point: more discriminative than FPFH, much slower at large radii.
struct Pfh {
  using Signature = pcl::PFHSignature125;
  static constexpr int kDimension = 125;
  static constexpr std::string_view kName = "pfh";
  static const float* values(const Signature& s) { return s.histogram; }
  static float* values(Signature& s) { return s.histogram; }
  static void compute(const FeatureSurface& surface, const pcl::Indices& keypoints,
                      const DescriptorConfig& c, pcl::PointCloud<Signature>& out) {
    pcl::PFHEstimation<pcl::PointNormal, pcl::PointNormal, Signature> est;
    feature_detail::setCommon(est, surface, keypoints, c);
    est.setInputNormals(surface.cloud);
    est.compute(out);
  }
};

/// Signature of Histograms of OrienTations (Tombari et al. 2010): normal-angle histograms in
/// the cells of a spherical grid aligned with a repeatable local reference frame. On lifted
/// 2D data every normal is perpendicular to the frame's z axis, which flattens it.
struct Shot {
  using Signature = pcl::SHOT352;
  static constexpr int kDimension = 352;
  static constexpr std::string_view kName = "shot";
  static const float* values(const Signature& s) { return s.descriptor; }
  static float* values(Signature& s) { return s.descriptor; }
  static void compute(const FeatureSurface& surface, const pcl::Indices& keypoints,
                      const DescriptorConfig& c, pcl::PointCloud<Signature>& out) {
    pcl::SHOTEstimation<pcl::PointNormal, pcl::PointNormal, Signature, pcl::ReferenceFrame> est;
    feature_detail::setCommon(est, surface, keypoints, c);
    est.setInputNormals(surface.cloud);
    est.setLRFRadius(c.radius);
    est.compute(out);
  }
};

/// 3D shape context (Frome et al. 2004): point counts in log-polar shells around the normal.
/// Its azimuth origin is arbitrary (PCL fixes it with a seeded random vector), so it is not
/// invariant to rotations about the normal: prefer UniqueShapeContext for localization.
struct ShapeContext3d {
  using Signature = pcl::ShapeContext1980;
  static constexpr int kDimension = 1980;
  static constexpr std::string_view kName = "3dsc";
  static const float* values(const Signature& s) { return s.descriptor; }
  static float* values(Signature& s) { return s.descriptor; }
  static void compute(const FeatureSurface& surface, const pcl::Indices& keypoints,
                      const DescriptorConfig& c, pcl::PointCloud<Signature>& out) {
    pcl::ShapeContext3DEstimation<pcl::PointNormal, pcl::PointNormal, Signature> est(false);
    feature_detail::setCommon(est, surface, keypoints, c);
    est.setInputNormals(surface.cloud);
    est.setMinimalRadius(c.shape_context_min_radius);
    est.setPointDensityRadius(c.shape_context_density_radius);
    est.compute(out);
  }
};

/// Unique shape context (Tombari et al. 2010): the 3D shape context in a unique local
/// reference frame, so no azimuth ambiguity.
struct UniqueShapeContext {
  using Signature = pcl::UniqueShapeContext1960;
  static constexpr int kDimension = 1960;
  static constexpr std::string_view kName = "usc";
  static const float* values(const Signature& s) { return s.descriptor; }
  static float* values(Signature& s) { return s.descriptor; }
  static void compute(const FeatureSurface& surface, const pcl::Indices& keypoints,
                      const DescriptorConfig& c, pcl::PointCloud<Signature>& out) {
    pcl::UniqueShapeContext<pcl::PointNormal, Signature, pcl::ReferenceFrame> est;
    feature_detail::setCommon(est, surface, keypoints, c);
    est.setMinimalRadius(c.shape_context_min_radius);
    est.setPointDensityRadius(c.shape_context_density_radius);
    est.setLocalRadius(c.radius);
    est.compute(out);
  }
};

/// Ensemble of Shape Functions (Wohlkinger and Vincze 2011), a global descriptor computed
/// here on each keypoint's neighbourhood (scaled to the unit sphere by PCL, so it ignores
/// size). PCL seeds ESF's sampling with the wall clock: its descriptors are not reproducible
/// run to run, and it is slow (20000 sampled triplets per keypoint).
struct Esf {
  using Signature = pcl::ESFSignature640;
  static constexpr int kDimension = 640;
  static constexpr std::string_view kName = "esf";
  static const float* values(const Signature& s) { return s.histogram; }
  static float* values(Signature& s) { return s.histogram; }
  static void compute(const FeatureSurface& surface, const pcl::Indices& keypoints,
                      const DescriptorConfig& c, pcl::PointCloud<Signature>& out) {
    out.clear();
    pcl::Indices nn;
    std::vector<float> d2;
    pcl::PointCloud<pcl::PointNormal>::Ptr local(new pcl::PointCloud<pcl::PointNormal>);
    pcl::PointCloud<Signature> one;
    for (const int k : keypoints) {
      Signature s;
      std::fill_n(s.histogram, kDimension, std::numeric_limits<float>::quiet_NaN());
      if (surface.search->radiusSearch((*surface.cloud)[static_cast<std::size_t>(k)], c.radius, nn,
                                       d2) >= 3) {
        local->clear();
        for (int j : nn) local->push_back((*surface.cloud)[static_cast<std::size_t>(j)]);
        pcl::ESFEstimation<pcl::PointNormal, Signature> est;
        est.setInputCloud(local);
        est.compute(one);
        if (one.size() == 1) s = one[0];
      }
      out.push_back(s);
    }
  }
};

}  // namespace descriptors

/// What a descriptor tag provides.
template <class D>
concept FeatureDescriptor = requires(const typename D::Signature& cs, typename D::Signature& s,
                                     const FeatureSurface& surface, const pcl::Indices& keypoints,
                                     const DescriptorConfig& c,
                                     pcl::PointCloud<typename D::Signature>& out) {
  { D::kDimension } -> std::convertible_to<int>;
  { D::kName } -> std::convertible_to<std::string_view>;
  { D::values(cs) } -> std::same_as<const float*>;
  { D::values(s) } -> std::same_as<float*>;
  D::compute(surface, keypoints, c, out);
};

/// Descriptors of `D` at the keypoints of `surface`; keypoints whose descriptor is undefined
/// (too few neighbours: PCL fills it with NaN) are left out.
template <FeatureDescriptor D>
FeatureSet computeDescriptors(const FeatureSurface& surface, const pcl::Indices& keypoints,
                              const DescriptorConfig& config) {
  if (!(config.radius > 0.0f)) throw Error("descriptors: radius must be > 0");
  FeatureSet set;
  set.descriptor = std::string(D::kName);
  set.dimension = D::kDimension;
  set.surface_points = surface.size();
  if (keypoints.empty() || surface.cloud->empty()) return set;
  pcl::PointCloud<typename D::Signature> sig;
  {
    feature_detail::PclFeatureQuietScope quiet;
    D::compute(surface, keypoints, config, sig);
  }
  if (sig.size() != keypoints.size()) {
    throw Error(std::string("descriptors: PCL computed ") + std::to_string(sig.size()) + " " +
                std::string(D::kName) + " descriptors for " + std::to_string(keypoints.size()) +
                " keypoints");
  }
  for (std::size_t i = 0; i < keypoints.size(); ++i) {
    const float* v = D::values(sig[i]);
    if (!std::all_of(v, v + D::kDimension, [](float x) { return std::isfinite(x); })) continue;
    if (std::all_of(v, v + D::kDimension, [](float x) { return x == 0.0f; })) continue;
    const auto& p = (*surface.cloud)[static_cast<std::size_t>(keypoints[i])];
    set.points.emplace_back(p.x, p.y, p.z);
    set.normals.emplace_back(p.normal_x, p.normal_y, p.normal_z);
    set.descriptors.insert(set.descriptors.end(), v, v + D::kDimension);
  }
  return set;
}

/// Surface, keypoints and descriptors in one call.
template <FeatureDescriptor D>
FeatureSet computeFeatures(const std::vector<Eigen::Vector3f>& points, FeatureSpace space,
                           const FeatureConfig& config, const NormalOrientation& orientation = {}) {
  const FeatureSurface surface = makeFeatureSurface(points, space, config.surface, orientation);
  return computeDescriptors<D>(surface, detectKeypoints(surface, config.keypoints, space),
                               config.descriptor);
}

// --- matching --------------------------------------------------------------------------------

/// pcl::KdTreeFLANN over the descriptors of a FeatureSet (exact single kd-tree, as PCL's
/// registration uses). The representation copies only the descriptor values, never the local
/// reference frame some signatures carry.
template <FeatureDescriptor D>
class DescriptorIndex {
 public:
  using Signature = typename D::Signature;

  void build(const FeatureSet& set) {
    if (set.dimension != D::kDimension) {
      throw Error("descriptor index: the feature set holds '" + set.descriptor +
                  "' descriptors, not '" + std::string(D::kName) + "'");
    }
    cloud_.reset(new pcl::PointCloud<Signature>);
    cloud_->resize(set.size());
    for (std::size_t i = 0; i < set.size(); ++i) {
      std::copy_n(set.descriptor_data(i), D::kDimension, D::values((*cloud_)[i]));
    }
    tree_.reset(new pcl::KdTreeFLANN<Signature>(true));
    tree_->setPointRepresentation(typename Representation::ConstPtr(new Representation));
    if (!cloud_->empty()) tree_->setInputCloud(cloud_);
  }

  std::size_t size() const { return cloud_ ? cloud_->size() : 0; }

  /// The k nearest descriptors of `query` (D::kDimension floats), nearest first.
  int nearest(const float* query, int k, pcl::Indices& indices,
              std::vector<float>& squared_distances) const {
    indices.clear();
    squared_distances.clear();
    if (size() == 0 || k <= 0) return 0;
    Signature q{};
    std::copy_n(query, D::kDimension, D::values(q));
    return tree_->nearestKSearch(q, std::min<int>(k, static_cast<int>(size())), indices,
                                 squared_distances);
  }

 private:
  class Representation : public pcl::PointRepresentation<Signature> {
   public:
    using ConstPtr = typename pcl::PointRepresentation<Signature>::ConstPtr;
    Representation() { this->nr_dimensions_ = D::kDimension; }
    void copyToFloatArray(const Signature& p, float* out) const override {
      std::copy_n(D::values(p), D::kDimension, out);
    }
  };

  typename pcl::PointCloud<Signature>::Ptr cloud_;
  std::shared_ptr<pcl::KdTreeFLANN<Signature>> tree_;
};

}  // namespace drl
