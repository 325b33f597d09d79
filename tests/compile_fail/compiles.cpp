// The control case: the same minimal policies, correct, compile (so a failure of the other
// cases comes from what each gets wrong, not from common.hpp).
#include "common.hpp"

int main() {
  drl::Localizer<drl::Policies<drl::WithMap<cf::Map>, drl::WithPreprocessor<cf::PassThrough>,
                               drl::WithTracking<cf::StayPut>>>
      loc;
  const std::vector<Eigen::Vector3d> cloud(10, Eigen::Vector3d::Zero());
  return loc.update(cloud, drl::Pose3::Identity(), 0.0).accepted() ? 1 : 0;
}
