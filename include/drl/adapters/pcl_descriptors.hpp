#pragma once
// Descriptors at the keypoints of the feature surface (paper section 2.3), as compile-time tag
// types in drl::descriptors, all made by one template (descriptors::PclDescriptor): FPFH (Rusu
// et al., "Fast Point Feature Histograms for 3D registration", ICRA 2009), PFH (Rusu et al.
// 2008), SHOT (Tombari et al. 2010), 3D shape context (Frome et al. 2004), unique shape context
// (Tombari et al. 2010) and ESF (Wohlkinger and Vincze 2011) on each keypoint's neighbourhood.
//
// Why tags: every descriptor has its own PCL signature type (33 to 1980 floats, some with a
// reference frame), and that type flows into the descriptor kd-tree and the estimator; an enum
// would instantiate all six estimators and kd-trees in every translation unit (the PCL feature
// headers already cost tens of seconds per TU) and still need a type switch at every use.

#include <pcl/features/3dsc.h>
#include <pcl/features/esf.h>
#include <pcl/features/fpfh.h>
#include <pcl/features/pfh.h>
#include <pcl/features/shot.h>
#include <pcl/features/usc.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <concepts>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "drl/adapters/pcl_console_quiet.hpp"
#include "drl/adapters/pcl_feature_surface.hpp"
#include "drl/adapters/pcl_feature_types.hpp"
#include "drl/adapters/pcl_keypoints.hpp"
#include "drl/core/error.hpp"

namespace drl {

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

/// One PCL descriptor as a tag: its signature type, the array holding its `Dim` values, and a
/// `Setup` with its name and either the PCL estimator (Estimator, set up on the surface and
/// keypoints, then configure(est, surface, config)) or its own compute().
template <class Sig, int Dim, float (Sig::*Values)[Dim], class Setup>
struct PclDescriptor {
  using Signature = Sig;
  static constexpr int kDimension = Dim;
  static constexpr std::string_view kName = Setup::kName;
  static const float* values(const Signature& s) { return s.*Values; }
  static float* values(Signature& s) { return s.*Values; }
  static void compute(const FeatureSurface& surface, const pcl::Indices& keypoints,
                      const DescriptorConfig& c, pcl::PointCloud<Signature>& out) {
    if constexpr (requires { typename Setup::Estimator; }) {
      typename Setup::Estimator est;
      feature_detail::setCommon(est, surface, keypoints, c);
      Setup::configure(est, surface, c);
      est.compute(out);
    } else {
      Setup::compute(surface, keypoints, c, out);
    }
  }
};

namespace setup {
using P = pcl::PointNormal;

struct Fpfh {
  static constexpr std::string_view kName = "fpfh";
  using Estimator = pcl::FPFHEstimation<P, P, pcl::FPFHSignature33>;
  static void configure(Estimator& est, const FeatureSurface& s, const DescriptorConfig&) {
    est.setInputNormals(s.cloud);
  }
};

struct Pfh {
  static constexpr std::string_view kName = "pfh";
  using Estimator = pcl::PFHEstimation<P, P, pcl::PFHSignature125>;
  static void configure(Estimator& est, const FeatureSurface& s, const DescriptorConfig&) {
    est.setInputNormals(s.cloud);
  }
};

struct Shot {
  static constexpr std::string_view kName = "shot";
  using Estimator = pcl::SHOTEstimation<P, P, pcl::SHOT352, pcl::ReferenceFrame>;
  static void configure(Estimator& est, const FeatureSurface& s, const DescriptorConfig& c) {
    est.setInputNormals(s.cloud);
    est.setLRFRadius(c.radius);
  }
};

struct ShapeContext3d {
  static constexpr std::string_view kName = "3dsc";
  using Estimator = pcl::ShapeContext3DEstimation<P, P, pcl::ShapeContext1980>;  // not random
  static void configure(Estimator& est, const FeatureSurface& s, const DescriptorConfig& c) {
    est.setInputNormals(s.cloud);
    est.setMinimalRadius(c.shape_context_min_radius);
    est.setPointDensityRadius(c.shape_context_density_radius);
  }
};

struct UniqueShapeContext {
  static constexpr std::string_view kName = "usc";
  using Estimator = pcl::UniqueShapeContext<P, pcl::UniqueShapeContext1960, pcl::ReferenceFrame>;
  static void configure(Estimator& est, const FeatureSurface&, const DescriptorConfig& c) {
    est.setMinimalRadius(c.shape_context_min_radius);
    est.setPointDensityRadius(c.shape_context_density_radius);
    est.setLocalRadius(c.radius);
  }
};

/// ESF is a global descriptor: PCL's estimator runs once per keypoint neighbourhood.
struct Esf {
  static constexpr std::string_view kName = "esf";
  using Signature = pcl::ESFSignature640;
  static constexpr int kDimension = 640;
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

}  // namespace setup

/// Fast Point Feature Histograms (Rusu et al. 2009): 3 x 11 bins of the Darboux-frame angles
/// to the neighbours, re-weighted with the neighbours' own simplified histograms. O(k) per
/// point; the descriptor DRL uses.
using Fpfh = PclDescriptor<pcl::FPFHSignature33, 33, &pcl::FPFHSignature33::histogram, setup::Fpfh>;

/// Point Feature Histograms (Rusu et al. 2008): 5^3 bins over every pair of neighbours,
/// O(k^2) per point: more discriminative than FPFH, much slower at large radii.
using Pfh = PclDescriptor<pcl::PFHSignature125, 125, &pcl::PFHSignature125::histogram, setup::Pfh>;

/// Signature of Histograms of OrienTations (Tombari et al. 2010): normal-angle histograms in
/// the cells of a spherical grid aligned with a repeatable local reference frame. On lifted
/// 2D data every normal is perpendicular to the frame's z axis, which flattens it.
using Shot = PclDescriptor<pcl::SHOT352, 352, &pcl::SHOT352::descriptor, setup::Shot>;

/// 3D shape context (Frome et al. 2004): point counts in log-polar shells around the normal.
/// Its azimuth origin is arbitrary (PCL fixes it with a seeded random vector), so it is not
/// invariant to rotations about the normal: prefer UniqueShapeContext for localization.
using ShapeContext3d = PclDescriptor<pcl::ShapeContext1980, 1980,
                                     &pcl::ShapeContext1980::descriptor, setup::ShapeContext3d>;

/// Unique shape context (Tombari et al. 2010): the 3D shape context in a unique local
/// reference frame, so no azimuth ambiguity.
using UniqueShapeContext =
    PclDescriptor<pcl::UniqueShapeContext1960, 1960, &pcl::UniqueShapeContext1960::descriptor,
                  setup::UniqueShapeContext>;

/// Ensemble of Shape Functions (Wohlkinger and Vincze 2011), a global descriptor computed
/// here on each keypoint's neighbourhood (scaled to the unit sphere by PCL, so it ignores
/// size). PCL seeds ESF's sampling with the wall clock: its descriptors are not reproducible
/// run to run, and it is slow (20000 sampled triplets per keypoint).
using Esf = PclDescriptor<pcl::ESFSignature640, 640, &pcl::ESFSignature640::histogram, setup::Esf>;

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
    // SHOT reports every point whose local reference frame is undefined (all of them on some
    // lifted 2D data); those keypoints are dropped from the result anyway.
    detail::PclConsoleQuiet quiet;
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
}  // namespace drl
