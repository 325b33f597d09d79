// The configured 6 DoF localizer compiled once (tools/include/drl/compiled/
// configured_spatial_localizers.hpp declares what is defined here).
#include "drl/compiled/configured_spatial_localizers.hpp"

namespace drl {
DRL_CONFIGURED_SPATIAL_LOCALIZERS()
}  // namespace drl
