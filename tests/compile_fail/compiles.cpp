// The control case: the same minimal policies, correct, compile (so a failure of the other
// cases comes from what each gets wrong, not from common.hpp).
// The point_wrong_dimension case builds this file with CF_POINT=Eigen::Vector2f: a cloud of 2D
// points given to update() (drl clouds are 3D; planar scans enter as 3D points with z = 0),
// the only difference from the control.
#include "common.hpp"

#ifndef CF_POINT
#define CF_POINT Eigen::Vector3d
#endif

int main() {
  drl::Localizer<drl::Policies<drl::WithMap<cf::Map>, drl::WithPreprocessor<cf::PassThrough>,
                               drl::WithTracking<cf::StayPut>>>
      loc;
  const std::vector<CF_POINT> cloud(10, CF_POINT::Zero());
  return loc.update(cloud, drl::Pose3::Identity(), 0.0).accepted() ? 1 : 0;
}
