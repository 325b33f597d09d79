#pragma once
// Keypoints on the feature surface (drl/adapters/pcl_feature_types.hpp): every point, a
// uniform voxel subset, ISS 3D (Zhong, "Intrinsic shape signatures", ICCV workshops 2009) or
// SIFT 3D (Lowe's difference of Gaussians in scale space, PCL's 3D version) on the curvature
// field, chosen at run time (KeypointMethod): keypoints only produce indices into the surface.

#include <pcl/keypoints/iss_3d.h>
#include <pcl/keypoints/sift_keypoint.h>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <numeric>
#include <vector>

#include "drl/adapters/pcl_console_quiet.hpp"
#include "drl/adapters/pcl_feature_types.hpp"
#include "drl/core/error.hpp"

namespace drl {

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
  detail::PclConsoleQuiet quiet;  // the detectors warn about every degenerate neighbourhood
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
}  // namespace drl
