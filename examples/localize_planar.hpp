#pragma once
// drl_localize's pieces, one function per translation unit (examples/drl_localize/*.cpp):
// the 3 DoF replay once per global stage, and the 6 DoF program for point-cloud maps. Only
// declarations here, so drl_localize.cpp (options, loading, dispatch) compiles without any
// Localizer, and the pipelines compile in parallel, each in its own file.
//
// Include this header first in each of those files: under AddressSanitizer Eigen's aligned
// allocator differs from the plain malloc Debian's PCL libraries use, and the feature-based
// global stage passes Eigen-allocated blocks across that boundary (see
// tests/test_pcl_global.cpp). The definition must precede the first Eigen include, and be the
// same in every file of the program (one definition rule).
#include "drl/core/address_sanitizer.hpp"  // includes nothing: may precede Eigen
#if DRL_ADDRESS_SANITIZER && !defined(EIGEN_MALLOC_ALREADY_ALIGNED)
#define EIGEN_MALLOC_ALREADY_ALIGNED 1
#endif

#include <chrono>
#include <optional>
#include <string>
#include <vector>

#include "drl/core/occupancy_grid.hpp"
#include "drl/core/pose.hpp"
#include "drl/pipeline/planar_pipeline_config.hpp"
#include "drl/replay/dataset.hpp"

namespace drl::examples {

/// drl_localize's options for a grid map (see its --help).
struct PlanarOptions {
  std::string dataset, map, config, trajectory, diagnostics;
  std::string map_update;  // --map-update: overrides the parameter file's map_update.mode
  std::string save_map;    // --save-map: the updated map as a map_server yaml + pgm
  std::optional<std::string> map_cache;  // --map-cache: overrides map.cache
  /// When main() started: the summary's start-up is from here to the first update's pose.
  std::chrono::steady_clock::time_point started = std::chrono::steady_clock::now();
  std::vector<std::string> scan_topics;  // every laser topic of the dataset when empty
  std::string base_frame = "base_footprint";
  std::string odom_frame = "odom";
  std::optional<Pose2> initial_pose;  // none: the global stage finds the first pose
  bool quiet = false;
  bool odometry_only = false;  // baseline: dead reckoning from the initial pose, no registration
  bool slam = false;           // --slam: no map; the first scan starts one (slamSeedGrid)
  double merge_window = 0.2;   // s: other lasers' scans older than this are not merged
};

/// The replay with the global stage cfg.global.method names; returns the exit code (0).
/// Throws cli::BadInput / drl::Error on bad input.
int replayPlanarWithoutGlobal(const PlanarOptions& o, const PlanarPipelineConfig& cfg,
                              const OccupancyGrid& grid, const Dataset& data);
int replayPlanarBranchAndBound(const PlanarOptions& o, const PlanarPipelineConfig& cfg,
                               const OccupancyGrid& grid, const Dataset& data);
int replayPlanarFeatures(const PlanarOptions& o, const PlanarPipelineConfig& cfg,
                         const OccupancyGrid& grid, const Dataset& data);

/// drl_localize_3d's whole program (runSpatial, examples/localize_3d_run.hpp), compiled in its
/// own file; returns the exit code.
int runSpatialProgram(int argc, char** argv);

}  // namespace drl::examples
