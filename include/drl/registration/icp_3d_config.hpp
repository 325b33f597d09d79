#pragma once
// Parameters of the 3D ICP (drl/registration/icp_3d.hpp).

#include "drl/registration/icp_config.hpp"

namespace drl {

using Icp3Config = IcpConfig<3>;

}  // namespace drl
