// drl_localize's 3 DoF replay with the branch-and-bound global stage (global.method:
// branch_and_bound, the default), compiled on its own: see examples/localize_planar.hpp.
// clang-format off
#include "localize_planar_replay.hpp"  // first: see localize_planar.hpp
// clang-format on
#include "drl/global/branch_and_bound_2d.hpp"

namespace drl::examples {

int replayPlanarBranchAndBound(const PlanarOptions& o, const PlanarPipelineConfig& cfg,
                               const OccupancyGrid& grid, const Dataset& data) {
  return replayPlanar(o, cfg, grid, data, makePlanarGlobal<BranchAndBound2D>(cfg));
}

}  // namespace drl::examples
