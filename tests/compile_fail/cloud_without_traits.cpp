// Misuse: a point storage without drl::CloudTraits given to update().
#include "common.hpp"

struct MyScan {
  std::vector<float> xyz;
};

int main() {
  drl::Localizer<drl::Policies<drl::WithMap<cf::Map>, drl::WithPreprocessor<cf::PassThrough>,
                               drl::WithTracking<cf::StayPut>>>
      loc;
  const MyScan scan;
  return loc.update(scan, drl::Pose3::Identity(), 0.0).accepted() ? 1 : 0;
}
