// The configured 3 DoF localizers compiled once (tools/include/drl/compiled/
// configured_planar_localizers.hpp declares what is defined here).
#include "drl/compiled/configured_planar_localizers.hpp"

namespace drl {
DRL_CONFIGURED_PLANAR_LOCALIZERS()
}  // namespace drl
