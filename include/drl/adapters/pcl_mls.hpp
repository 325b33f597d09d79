#pragma once
// Moving-least-squares surface smoothing of a map through pcl::MovingLeastSquares: every point
// is projected onto a local polynomial fitted to its neighbours within search_radius, which
// flattens sensor noise on surfaces (thick, fuzzy walls in a map built from depth frames) and
// gives smooth normals. For maps, offline: it costs tens of ms per 1000 points, far too much per
// frame. One of the few headers that include PCL; the rest of drl does not need it.
//
// Linking. PCL compiles MovingLeastSquares<PointXYZ, PointNormal> into libpcl_surface, which
// drl::pcl links, so by default only the declarations are included. A program that cannot link
// pcl_surface defines DRL_PCL_MLS_HEADER_ONLY: PCL's template implementation
// (pcl/surface/impl/mls.hpp) is then compiled into the including translation unit. That file
// also defines a few non-inline pcl::MLSResult functions, so in that mode include this header in
// only one translation unit of a program.

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/surface/mls.h>
// Under AddressSanitizer Eigen stops assuming glibc's malloc is 16-byte aligned and stores the
// original pointer before each aligned block, while PCL's libraries (built without ASan) do
// not: a cloud allocated inside libpcl_surface and freed here then reads outside its block.
// Compiling MLS into this translation unit keeps allocation and release on one side.
#include "drl/core/address_sanitizer.hpp"
#if DRL_ADDRESS_SANITIZER && !defined(DRL_PCL_MLS_HEADER_ONLY)
#define DRL_PCL_MLS_HEADER_ONLY
#endif
#ifdef DRL_PCL_MLS_HEADER_ONLY
// GCC 12 reports a false maybe-uninitialized in PCL's centroid code (an Eigen::Vector4d filled
// through SSE stores) once it is inlined into this translation unit: PCL's code, not ours to
// fix, and -Werror would otherwise refuse it.
#pragma GCC diagnostic push
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <pcl/surface/impl/mls.hpp>
#define DRL_PCL_MLS_POP_DIAGNOSTIC
#endif

#include <cmath>
#include <vector>

#include "drl/core/error.hpp"
#include "drl/core/point_cloud.hpp"

namespace drl {

struct MlsOptions {
  double search_radius = 0.05;  // m: neighbourhood of the fit (3 - 5 x the point spacing)
  int polynomial_order = 2;     // 0 = project onto the local plane only, 2 = quadratic surface
  bool compute_normals = true;  // normals of the fitted surface
};

/// Smoothed copy of `map`: points projected onto their MLS surface, with the surface normals
/// when compute_normals (PCL leaves their sign arbitrary; where `map` has normals each new
/// normal is flipped to agree with the input one). Points with fewer than 3 neighbours within
/// search_radius are dropped, so the output can be smaller than the input.
inline PointCloud smoothMls(const PointCloud& map, const MlsOptions& options = {}) {
  if (!(options.search_radius > 0.0) || !std::isfinite(options.search_radius)) {
    throw Error("MLS smoothing: search radius must be > 0");
  }
  if (options.polynomial_order < 0 || options.polynomial_order > 5) {
    throw Error("MLS smoothing: polynomial order must be in 0 .. 5");
  }
  auto in = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  std::vector<int> source;  // input index of each point given to PCL
  in->reserve(map.size());
  for (std::size_t i = 0; i < map.size(); ++i) {
    const Eigen::Vector3f& p = map.points[i];
    if (!p.allFinite()) continue;
    in->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
    source.push_back(static_cast<int>(i));
  }
  PointCloud out;
  if (in->empty()) return out;
  pcl::MovingLeastSquares<pcl::PointXYZ, pcl::PointNormal> mls;
  mls.setInputCloud(in);
  mls.setSearchMethod(pcl::make_shared<pcl::search::KdTree<pcl::PointXYZ>>());
  mls.setSearchRadius(options.search_radius);
  mls.setPolynomialOrder(options.polynomial_order);
  mls.setComputeNormals(options.compute_normals);
  pcl::PointCloud<pcl::PointNormal> result;
  mls.process(result);
  // Which input point each output came from, to orient the normals like the input's.
  const pcl::PointIndicesPtr from = mls.getCorrespondingIndices();
  const bool orient =
      map.hasNormals() && options.compute_normals && from && from->indices.size() == result.size();
  out.reserve(result.size());
  for (std::size_t k = 0; k < result.size(); ++k) {
    const auto& p = result[k];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
    out.points.emplace_back(p.x, p.y, p.z);
    if (options.compute_normals) {
      Eigen::Vector3f n(p.normal_x, p.normal_y, p.normal_z);
      if (orient) {
        const auto idx = static_cast<std::size_t>(from->indices[k]);
        if (idx < source.size() && n.dot(map.normals[static_cast<std::size_t>(source[idx])]) < 0) {
          n = -n;
        }
      }
      out.normals.push_back(n);
    }
  }
  return out;
}

}  // namespace drl

#ifdef DRL_PCL_MLS_POP_DIAGNOSTIC
#pragma GCC diagnostic pop
#undef DRL_PCL_MLS_POP_DIAGNOSTIC
#endif
