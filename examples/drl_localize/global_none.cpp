// drl_localize's 3 DoF replay without a global stage (global.method: none), compiled on its
// own: see examples/localize_planar.hpp.
// clang-format off
#include "localize_planar_replay.hpp"  // first: see localize_planar.hpp
// clang-format on

namespace drl::examples {

int replayPlanarWithoutGlobal(const PlanarOptions& o, const PlanarPipelineConfig& cfg,
                              const OccupancyGrid& grid, const Dataset& data) {
  return replayPlanar(o, cfg, grid, data, NoStage{});
}

}  // namespace drl::examples
