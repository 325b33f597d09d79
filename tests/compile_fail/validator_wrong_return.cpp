// Misuse: a validator that answers with a bool instead of a drl::Validation.
#include "common.hpp"

struct BoolValidator {
  template <class Map>
  bool validate(const drl::ValidationConfig&, const drl::RegistrationResult& r, const Map&,
                const std::vector<typename Map::Vec>&, const drl::Pose3&,
                const std::optional<drl::Pose3>&) const {
    return r.usable();
  }
};

int main() {
  drl::Localizer<drl::Policies<drl::WithMap<cf::Map>, drl::WithPreprocessor<cf::PassThrough>,
                               drl::WithTracking<cf::StayPut>, drl::WithValidator<BoolValidator>>>
      loc;
  const std::vector<Eigen::Vector3f> cloud;
  return loc.update(cloud, drl::Pose3::Identity(), 0.0).accepted() ? 1 : 0;
}
