// Uses core types, a PCL cloud through the adapter and the transform buffer from the installed
// headers; exits non-zero if anything computes wrongly.
#include <pcl/point_types.h>

#include <cmath>
#include <cstdio>
#include <drl/adapters/pcl_cloud.hpp>
#include <drl/core/pose.hpp>
#include <drl/core/transform_buffer.hpp>

int main() {
  pcl::PointCloud<pcl::PointNormal> cloud;
  pcl::PointNormal p;
  p.x = 1.0f;
  p.y = 2.0f;
  p.z = 3.0f;
  p.normal_x = 0.0f;
  p.normal_y = 0.0f;
  p.normal_z = 1.0f;
  cloud.push_back(p);
  if (drl::cloudSize(cloud) != 1 || !drl::cloudHasNormals(cloud)) return 1;

  drl::TransformBuffer tf;
  tf.add("odom", "base", 0.0, drl::toPose3(drl::makePose2(0, 0, 0)));
  tf.add("odom", "base", 1.0, drl::toPose3(drl::makePose2(2, 0, 0)));
  const drl::Pose3 mid = tf.lookup("odom", "base", 0.5);
  if (std::abs(mid.translation().x() - 1.0) > 1e-12) return 2;
  std::printf("drl consumer: ok\n");
  return 0;
}
