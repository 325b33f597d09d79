// Misuse: a cloud of 2D points given to update() (drl clouds are 3D; planar scans enter as
// 3D points with z = 0).
#include "common.hpp"

int main() {
  drl::Localizer<drl::Policies<drl::WithMap<cf::Map>, drl::WithPreprocessor<cf::PassThrough>,
                               drl::WithTracking<cf::StayPut>>>
      loc;
  const std::vector<Eigen::Vector2f> cloud(10, Eigen::Vector2f::Zero());
  return loc.update(cloud, drl::Pose3::Identity(), 0.0).accepted() ? 1 : 0;
}
