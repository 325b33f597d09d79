#pragma once
// PCA normals (pcaNormal): the normal of a point is the eigenvector of the smallest eigenvalue
// of the covariance of its neighbours (k nearest, or all within a radius), turned to face a
// viewpoint (the sensor origin for a sensor cloud, so normals point back at the sensor);
// curvature is lambda_min / (lambda_0 + lambda_1 + lambda_2), 0 on a plane and 1/3 for
// isotropic scatter (as PCL's NormalEstimation defines "surface variation").
//
// filter(in, out) keeps the points that got a normal (at least 3 neighbours, a non-degenerate
// covariance) and leaves their normals and curvatures in normals() / curvatures(), one per
// output point; compute() gives one normal per input point instead (NaN where none).

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "drl/core/error.hpp"
#include "drl/core/point_cloud.hpp"
#include "drl/filters/neighbour_grid.hpp"
#include "drl/filters/pca_normal.hpp"

namespace drl {

class NormalEstimation {
 public:
  /// k nearest neighbours (the point itself included), optionally also bounded by `radius`
  /// (0 = unbounded). With k = 0 every neighbour within `radius` is used.
  explicit NormalEstimation(std::size_t k = 16, float radius = 0.0f,
                            const Eigen::Vector3f& viewpoint = Eigen::Vector3f::Zero())
      : k_(k), radius_(radius), viewpoint_(viewpoint) {
    if (k == 0 && !(radius > 0.0f)) {
      throw Error("normal estimation: give k >= 3 or a radius > 0");
    }
    if (k != 0 && k < 3) throw Error("normal estimation: k must be >= 3 (or 0 with a radius)");
    if (!(radius >= 0.0f) || !std::isfinite(radius)) {
      throw Error("normal estimation: radius must be >= 0");
    }
  }

  void setViewpoint(const Eigen::Vector3f& v) { viewpoint_ = v; }
  const Eigen::Vector3f& viewpoint() const { return viewpoint_; }

  /// One normal and curvature per input point; NaN normal and curvature where there were too
  /// few neighbours.
  void compute(const std::vector<Eigen::Vector3f>& points, std::vector<Eigen::Vector3f>& normals,
               std::vector<float>& curvatures) {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    normals.assign(points.size(), Eigen::Vector3f::Constant(nan));
    curvatures.assign(points.size(), nan);
    if (k_ == 0) {
      grid_.build(points, radius_);
    } else {
      grid_.suggestCellSize(points, k_);  // builds the grid
    }
    const float max_r = radius_ > 0.0f ? radius_ : std::numeric_limits<float>::infinity();
    const auto estimate = [&](std::size_t i, const auto& for_each_neighbour) {
      const Eigen::Vector3f& p = points[i];
      PcaAccumulator<3> acc;  // offsets from p (see pca_normal.hpp)
      for_each_neighbour([&](std::uint32_t j) { acc.add((points[j] - p).cast<double>()); });
      if (acc.count() < 3) return;
      const PcaNormal<3> pca = pcaNormal<3>(acc.covariance());
      const Eigen::Vector3d& ev = pca.eigenvalues;  // ascending
      const double total = ev.sum();
      if (!(total > 0.0) || !(ev(1) > 1e-6 * total)) return;  // a line or a single point
      Eigen::Vector3f nrm = pca.normal.cast<float>().normalized();
      if (nrm.dot(viewpoint_ - p) < 0.0f) nrm = -nrm;
      normals[i] = nrm;
      curvatures[i] = static_cast<float>(std::max(0.0, ev(0)) / total);
    };
    if (k_ == 0) {
      for (std::size_t i = 0; i < points.size(); ++i) {
        if (!points[i].allFinite()) continue;
        estimate(i, [&](const auto& add) {
          grid_.forEachInRadius(points[i], radius_, [&](std::uint32_t j, float) { add(j); });
        });
      }
    } else {
      // k - 1 others: the point itself belongs to its neighbourhood, as in PCL.
      grid_.forEachKnn(
          k_ - 1, neighbours_,
          [&](std::uint32_t i, const auto& nb) {
            estimate(i, [&](const auto& add) {
              add(i);
              for (const auto& x : nb) add(x.second);
            });
          },
          max_r);
    }
  }

  /// out = the points that got a normal, in input order; their normals and curvatures are in
  /// normals() and curvatures(). `out` must not alias `in`.
  void filter(const std::vector<Eigen::Vector3f>& in, std::vector<Eigen::Vector3f>& out) {
    compute(in, all_normals_, all_curvatures_);
    out.clear();
    normals_.clear();
    curvatures_.clear();
    kept_.clear();
    for (std::size_t i = 0; i < in.size(); ++i) {
      if (!std::isfinite(all_curvatures_[i])) continue;
      out.push_back(in[i]);
      normals_.push_back(all_normals_[i]);
      curvatures_.push_back(all_curvatures_[i]);
      kept_.push_back(static_cast<std::uint32_t>(i));
    }
  }

  /// A cloud with normals: the points of `in` that got one (intensities follow when present).
  void filter(const PointCloud& in, PointCloud& out) {
    filter(in.points, out.points);
    out.normals = normals_;
    out.intensities.clear();
    if (in.intensities.size() == in.points.size()) {
      for (std::uint32_t i : kept_) out.intensities.push_back(in.intensities[i]);
    }
  }

  const std::vector<Eigen::Vector3f>& normals() const { return normals_; }
  const std::vector<float>& curvatures() const { return curvatures_; }
  const std::vector<std::uint32_t>& keptIndices() const { return kept_; }

 private:
  std::size_t k_;
  float radius_;
  Eigen::Vector3f viewpoint_;
  NeighbourGrid grid_;
  std::vector<NeighbourGrid::Neighbour> neighbours_;
  std::vector<Eigen::Vector3f> all_normals_, normals_;
  std::vector<float> all_curvatures_, curvatures_;
  std::vector<std::uint32_t> kept_;
};

}  // namespace drl
