// Misuse: a tracking policy with no align() (here it is misspelt).
#include "common.hpp"

struct NoAlign {
  drl::RegistrationResult allign(const cf::Map&, const std::vector<Eigen::Vector3f>&,
                                 const drl::Pose3&) const {
    return {};
  }
};

int main() {
  drl::Localizer<drl::Policies<drl::WithMap<cf::Map>, drl::WithPreprocessor<cf::PassThrough>,
                               drl::WithTracking<NoAlign>>>
      loc;
  return loc.hasPose() ? 1 : 0;
}
