// drl_localize's 3 DoF replays without a global stage (global.method: none) and with the
// branch-and-bound global stage (branch_and_bound, the default), in one translation unit: they
// share the planar localizer's code, which costs more to compile than the global stage itself.
// The feature stage, with PCL's templates, has its own file (global_features.cpp).
// clang-format off
#include "localize_planar_replay.hpp"  // first: see localize_planar.hpp
// clang-format on
#include "drl/global/branch_and_bound_2d.hpp"

namespace drl::examples {

int replayPlanarWithoutGlobal(const PlanarOptions& o, const PlanarPipelineConfig& cfg,
                              const OccupancyGrid& grid, const Dataset& data) {
  return replayPlanar(o, cfg, grid, data, NoStage{});
}

int replayPlanarBranchAndBound(const PlanarOptions& o, const PlanarPipelineConfig& cfg,
                               const OccupancyGrid& grid, const Dataset& data) {
  return replayPlanar(o, cfg, grid, data, makePlanarGlobal<BranchAndBound2D>(cfg));
}

}  // namespace drl::examples
