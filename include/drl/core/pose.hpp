#pragma once
// SE(2) / SE(3) helpers on Eigen. drl represents every pose as Eigen::Isometry3d; 3 DoF poses
// are isometries with z = 0, roll = pitch = 0, and the helpers here convert between that and
// (x, y, yaw) or Eigen::Isometry2d so 3 DoF estimation stays exact (no z/roll/pitch drift).

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

namespace drl {

using Pose3 = Eigen::Isometry3d;
using Pose2 = Eigen::Isometry2d;

/// Wraps an angle to (-pi, pi].
inline double normalizeAngle(double a) {
  a = std::remainder(a, 2.0 * std::numbers::pi);
  return a <= -std::numbers::pi ? a + 2.0 * std::numbers::pi : a;
}

inline double degrees(double radians) { return radians * 180.0 / std::numbers::pi; }
inline double radians(double degrees) { return degrees * std::numbers::pi / 180.0; }

inline Pose2 makePose2(double x, double y, double yaw) {
  Pose2 p = Pose2::Identity();
  p.linear() = Eigen::Rotation2Dd(yaw).toRotationMatrix();
  p.translation() = Eigen::Vector2d(x, y);
  return p;
}

inline double yawOf(const Pose2& p) { return std::atan2(p.linear()(1, 0), p.linear()(0, 0)); }

/// Yaw of a 3D rotation (rotation about z of the ZYX Euler decomposition).
inline double yawOf(const Pose3& p) { return std::atan2(p.linear()(1, 0), p.linear()(0, 0)); }

inline Pose3 makePose3(double x, double y, double z, double roll, double pitch, double yaw) {
  Pose3 p = Pose3::Identity();
  p.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  p.translation() = Eigen::Vector3d(x, y, z);
  return p;
}

inline Pose3 makePose3(const Eigen::Vector3d& t, const Eigen::Quaterniond& q) {
  Pose3 p = Pose3::Identity();
  p.linear() = q.normalized().toRotationMatrix();
  p.translation() = t;
  return p;
}

/// Lifts a planar pose to SE(3) (z = 0, rotation about z).
inline Pose3 toPose3(const Pose2& p) {
  return makePose3(p.translation().x(), p.translation().y(), 0.0, 0.0, 0.0, yawOf(p));
}

/// Projects an SE(3) pose onto the plane: keeps x, y and yaw.
inline Pose2 toPose2(const Pose3& p) {
  return makePose2(p.translation().x(), p.translation().y(), yawOf(p));
}

/// Rotation angle of a relative rotation, in [0, pi].
inline double rotationAngle(const Eigen::Matrix3d& r) {
  return Eigen::AngleAxisd(Eigen::Quaterniond(r).normalized()).angle();
}

/// Interpolates between two poses: linear in translation, slerp in rotation; alpha in [0, 1].
inline Pose3 interpolate(const Pose3& a, const Pose3& b, double alpha) {
  const Eigen::Quaterniond qa(a.linear());
  const Eigen::Quaterniond qb(b.linear());
  Pose3 out = Pose3::Identity();
  out.linear() = qa.slerp(alpha, qb).normalized().toRotationMatrix();
  out.translation() = (1.0 - alpha) * a.translation() + alpha * b.translation();
  return out;
}

inline bool isFinite(const Pose3& p) { return p.matrix().allFinite(); }
inline bool isFinite(const Pose2& p) { return p.matrix().allFinite(); }

/// Re-orthonormalises the rotation (guards against drift after many compositions).
inline Pose3 orthonormalized(const Pose3& p) {
  Pose3 out = p;
  out.linear() = Eigen::Quaterniond(p.linear()).normalized().toRotationMatrix();
  return out;
}

}  // namespace drl
