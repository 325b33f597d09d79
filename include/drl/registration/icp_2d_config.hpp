#pragma once
// Parameters of the 2D ICP (drl/registration/icp_2d.hpp).

#include "drl/registration/icp_config.hpp"

namespace drl {

using Icp2Config = IcpConfig<2>;

}  // namespace drl
