#pragma once
// The feature surface (paper section 2.3): voxel centroids with oriented PCA normals and
// curvature, the cloud keypoints and descriptors are computed on (drl/adapters/
// pcl_feature_types.hpp describes the feature headers).

#include <pcl/kdtree/kdtree_flann.h>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cstdint>
#include <vector>

#include "drl/adapters/pcl_feature_types.hpp"
#include "drl/core/error.hpp"

namespace drl {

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
}  // namespace drl
