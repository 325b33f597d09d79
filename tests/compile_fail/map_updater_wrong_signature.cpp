// Misuse: a map updater that takes the cloud alone (it needs the map and the MapUpdate).
#include "common.hpp"

struct CloudOnly {
  void update(const std::vector<Eigen::Vector3f>&) {}
};

int main() {
  drl::Localizer<drl::Policies<drl::WithMap<cf::Map>, drl::WithPreprocessor<cf::PassThrough>,
                               drl::WithTracking<cf::StayPut>, drl::WithMapUpdater<CloudOnly>>>
      loc;
  return loc.hasPose() ? 1 : 0;
}
