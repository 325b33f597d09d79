// Misuse: a policy bundle that names no Tracking registration.
#include "common.hpp"

struct Incomplete : drl::DefaultPolicies {
  using Map = cf::Map;
  using Preprocessor = cf::PassThrough;
};

int main() {
  drl::Localizer<Incomplete> loc;
  return loc.hasPose() ? 1 : 0;
}
