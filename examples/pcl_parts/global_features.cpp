// drl_localize's 3 DoF replay with the feature-based global stage (global.method: features,
// FPFH through PCL, the paper's descriptor for 2D scans), compiled on its own: PCL's feature
// headers are the heaviest part of drl_localize. See examples/localize_planar.hpp.
// clang-format off
#include "localize_planar_replay.hpp"  // first: see localize_planar.hpp
// clang-format on
#include <filesystem>

#include "drl/adapters/pcl_feature_global.hpp"

namespace drl::examples {

int replayPlanarFeatures(const PlanarOptions& o, const PlanarPipelineConfig& cfg,
                         const OccupancyGrid& grid, const Dataset& data) {
  FeatureGlobalEstimator<descriptors::Fpfh> global;
  // The map's features are cached next to the map unless the configuration says otherwise.
  const std::string& cache = cfg.global.feature_cache;
  if (cache == "none") {
    global.config.cache_path.clear();
  } else if (cache.empty()) {
    global.config.cache_path = std::filesystem::path(o.map).replace_extension(".features").string();
  } else {
    global.config.cache_path = cache;
  }
  return replayPlanar(o, cfg, grid, data, std::move(global));
}

}  // namespace drl::examples
