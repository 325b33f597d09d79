#pragma once
// DRL's Euclidean validator (paper section 2.5). An inlier is a sensor point with a map point
// within inlier_distance once the cloud is placed at the estimated pose. The metrics:
//  - inlier percentage and inlier RMSE;
//  - angular distribution around the robot: the plane is split into sectors centred on the
//    robot; confidence is higher when inliers are found all around (coverage = fraction of all
//    sectors holding at least one inlier, as DRL counts it, so a scan seeing half the room
//    covers half) and lower when outliers outnumber inliers in many sectors (dominance, over
//    the sectors holding any point);
//  - translation / rotation correction versus the guess and versus the last accepted pose;
//  - free-space consistency (not in DRL): the fraction of beams that see through the map into
//    space it does not hold, and of those passing mapped structure at all before their end
//    (drl/validation/free_space_check.hpp), from the sensor origin the Localizer sets
//    (setSensorOrigin; the robot base when none).
// Every metric has a threshold; each stage (tracking, recovery, global) has its own config.

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <optional>
#include <vector>

#include "drl/core/pose.hpp"
#include "drl/registration/registration_result.hpp"
#include "drl/search/nearest.hpp"
#include "drl/validation/free_space_check.hpp"
#include "drl/validation/validation.hpp"
#include "drl/validation/validation_config.hpp"

namespace drl {

class EuclideanValidator {
 public:
  static constexpr int kMaxSectors = 64;

  /// Where the beams start, in the robot base frame (the Localizer sets it before each
  /// validation; only x and y count for a planar map).
  void setSensorOrigin(const Eigen::Vector3d& in_base) { sensor_origin_ = in_base.cast<float>(); }

  /// Works for planar maps (Vec = Vector2f, pose projected to SE(2)) and spatial maps
  /// (Vec = Vector3f); sectors are azimuth sectors around the robot's z axis in both.
  template <class Map>
  Validation validate(const ValidationConfig& c, const RegistrationResult& reg, const Map& map,
                      const std::vector<typename Map::Vec>& source, const Pose3& guess,
                      const std::optional<Pose3>& last_accepted) const {
    using Vec = typename Map::Vec;
    constexpr int D = Vec::RowsAtCompileTime;
    Validation v;
    v.points = static_cast<std::uint32_t>(source.size());
    if (!reg.usable()) v.reasons |= kRejectRegistrationFailed;
    if (!isFinite(reg.pose)) {
      v.reasons |= kRejectNonFinite;
      return v;
    }
    if (v.points < c.min_points) v.reasons |= kRejectTooFewPoints;

    Eigen::Matrix<float, D, D> R;
    Eigen::Matrix<float, D, 1> t;
    if constexpr (D == 2) {
      const Pose2 T = toPose2(reg.pose);
      R = T.linear().cast<float>();
      t = T.translation().cast<float>();
    } else {
      R = reg.pose.linear().cast<float>();
      t = reg.pose.translation().cast<float>();
    }
    const float inlier_d2 = c.inlier_distance * c.inlier_distance;
    const int sectors = std::clamp(c.angular_sectors, 1, kMaxSectors);
    std::array<std::uint32_t, kMaxSectors> in_sector{}, out_sector{};
    double sq = 0.0;
    for (const Vec& s : source) {
      const Nearest nn = map.search.nearest(R * s + t);
      // Sector of the point around the robot, in the robot frame.
      const double a = std::atan2(s.y(), s.x()) + std::numbers::pi;
      const int k = std::min(sectors - 1, static_cast<int>(a / (2.0 * std::numbers::pi) * sectors));
      if (nn.found() && nn.squared_distance <= inlier_d2) {
        ++v.inliers;
        sq += nn.squared_distance;
        ++in_sector[static_cast<std::size_t>(k)];
      } else {
        ++out_sector[static_cast<std::size_t>(k)];
      }
    }
    v.inlier_ratio = v.points ? static_cast<double>(v.inliers) / v.points : 0.0;
    v.inlier_rmse = v.inliers ? std::sqrt(sq / v.inliers) : 0.0;
    Vec origin;
    if constexpr (D == 2)
      origin = sensor_origin_.head<2>();
    else
      origin = sensor_origin_;
    if (c.max_free_space_violation_ratio < 1.0 || c.max_free_space_crossing_ratio < 1.0) {
      const FreeSpaceCount fs = countBeamsThroughMap(c, map, source, R, t, origin);
      v.free_space_beams = fs.beams;
      v.free_space_crossings = fs.crossings;
      v.free_space_violations = fs.violations;
      if (fs.beams) {
        v.free_space_crossing_ratio = static_cast<double>(fs.crossings) / fs.beams;
        v.free_space_violation_ratio = static_cast<double>(fs.violations) / fs.beams;
      }
    }
    int non_empty = 0, covered = 0, dominated = 0;
    for (int k = 0; k < sectors; ++k) {
      const auto in = in_sector[static_cast<std::size_t>(k)],
                 out = out_sector[static_cast<std::size_t>(k)];
      if (in + out == 0) continue;
      ++non_empty;
      covered += in > 0;
      dominated += out > in;
    }
    v.inlier_angular_coverage = static_cast<double>(covered) / sectors;
    v.outlier_angular_dominance = non_empty ? static_cast<double>(dominated) / non_empty : 1.0;

    const Pose3 from_guess = guess.inverse(Eigen::Isometry) * reg.pose;
    v.correction_translation = from_guess.translation().norm();
    v.correction_rotation = rotationAngle(from_guess.linear());
    if (last_accepted) {
      const Pose3 from_last = last_accepted->inverse(Eigen::Isometry) * reg.pose;
      v.from_last_translation = from_last.translation().norm();
      v.from_last_rotation = rotationAngle(from_last.linear());
    }

    if (v.inlier_ratio < c.min_inlier_ratio) v.reasons |= kRejectInlierRatio;
    if (v.inliers == 0 || v.inlier_rmse > c.max_inlier_rmse) v.reasons |= kRejectInlierRmse;
    if (v.inlier_angular_coverage < c.min_inlier_angular_coverage)
      v.reasons |= kRejectInlierAngularCoverage;
    if (v.outlier_angular_dominance > c.max_outlier_angular_dominance)
      v.reasons |= kRejectOutlierAngularDominance;
    if (v.correction_translation > c.max_correction_translation ||
        v.correction_rotation > c.max_correction_rotation) {
      v.reasons |= kRejectCorrectionFromGuess;
    }
    if (v.free_space_violation_ratio > c.max_free_space_violation_ratio ||
        v.free_space_crossing_ratio > c.max_free_space_crossing_ratio)
      v.reasons |= kRejectFreeSpace;
    if (v.from_last_translation > c.max_translation_from_last ||
        v.from_last_rotation > c.max_rotation_from_last) {
      v.reasons |= kRejectCorrectionFromLastPose;
    }
    v.accepted = v.reasons == kRejectNone;
    return v;
  }

 private:
  Eigen::Vector3f sensor_origin_ = Eigen::Vector3f::Zero();
};

}  // namespace drl
