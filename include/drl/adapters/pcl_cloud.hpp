#pragma once
// Adapter: pcl::PointCloud<P> as a drl cloud, without copies. Normals are detected at compile
// time from the point type (any P with normal_x/normal_y/normal_z, e.g. pcl::PointNormal).
// This is one of the few headers that include PCL; core headers never do.

#include <pcl/point_cloud.h>

#include "drl/core/cloud_traits.hpp"
#include "drl/core/point_cloud.hpp"

namespace drl {

namespace detail {
template <class P>
concept PclPointWithNormal = requires(const P& p) {
  p.normal_x;
  p.normal_y;
  p.normal_z;
};
}  // namespace detail

template <class P>
struct CloudTraits<pcl::PointCloud<P>> {
  static std::size_t size(const pcl::PointCloud<P>& c) { return c.size(); }
  static Eigen::Vector3f point(const pcl::PointCloud<P>& c, std::size_t i) {
    const P& p = c[i];
    return {p.x, p.y, p.z};
  }
};

template <detail::PclPointWithNormal P>
struct CloudTraits<pcl::PointCloud<P>> {
  static std::size_t size(const pcl::PointCloud<P>& c) { return c.size(); }
  static Eigen::Vector3f point(const pcl::PointCloud<P>& c, std::size_t i) {
    const P& p = c[i];
    return {p.x, p.y, p.z};
  }
  static bool hasNormals(const pcl::PointCloud<P>&) { return true; }
  static Eigen::Vector3f normal(const pcl::PointCloud<P>& c, std::size_t i) {
    const P& p = c[i];
    return {p.normal_x, p.normal_y, p.normal_z};
  }
};

}  // namespace drl
