#pragma once
// The Localizer's map update step (paper section 2.6), after an accepted pose: throttled by
// time and motion (MapUpdateThrottle, as DRL's minimum time between reference map updates),
// it hands the MapUpdater the preprocessed cloud registered into the map (its local frame),
// the pose and the sensor origin. The registered cloud lives in a buffer reused across
// updates, so the step allocates nothing once it has grown to the scan size.

#include <Eigen/Geometry>
#include <cmath>
#include <optional>
#include <span>
#include <vector>

#include "drl/core/pose.hpp"
#include "drl/mapping/map_update_config.hpp"
#include "drl/mapping/map_updater.hpp"

namespace drl::detail {

template <class Vec>
class MapUpdateStep {
 public:
  /// Runs the updater when the throttle allows; true when the map changed. `pose`: the
  /// accepted base pose (map local frame); `sensor_in_base`: the sensor origin in the base
  /// frame (rays for free-space clearing start there).
  template <class Updater, class Map>
  bool run(Updater& updater, Map& map, const std::vector<Vec>& source, const Pose3& pose,
           const Eigen::Vector3d& sensor_in_base, double stamp, const MapUpdateThrottle& t) {
    if (last_pose_) {
      const Pose3 step = last_pose_->inverse(Eigen::Isometry) * pose;
      const bool moved = step.translation().norm() >= t.min_translation ||
                         rotationAngle(step.linear()) >= t.min_rotation;
      if (stamp - last_stamp_ < t.min_interval || !moved) return false;
    }
    last_pose_ = pose;
    last_stamp_ = stamp;
    registered_.resize(source.size());
    constexpr int kDim = Vec::RowsAtCompileTime;
    const Eigen::Matrix<float, kDim, kDim> R =
        pose.linear().topLeftCorner<kDim, kDim>().template cast<float>();
    const Vec t_ = pose.translation().head<kDim>().template cast<float>();
    for (std::size_t i = 0; i < source.size(); ++i) registered_[i] = R * source[i] + t_;
    MapUpdate<Vec> u;
    u.cloud = std::span<const Vec>(registered_.data(), registered_.size());
    u.pose = pose;
    u.sensor_origin = pose * sensor_in_base;
    u.stamp = stamp;
    return updater.update(map, u);
  }

  /// Forget the throttle state (a new map or a reset pose).
  void reset() { last_pose_.reset(); }

 private:
  std::vector<Vec> registered_;
  std::optional<Pose3> last_pose_;
  double last_stamp_ = -INFINITY;
};

}  // namespace drl::detail
