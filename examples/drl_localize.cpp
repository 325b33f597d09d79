// drl_localize: replays a recorded or simulated dataset through the 3 DoF localization
// pipeline and writes the estimated trajectory (TUM) and per-update diagnostics (CSV).
//
//   drl_localize --dataset DIR --map MAP.yaml [--initial-pose "x y yaw"] [options]
//                [--map-update none|points-full|points-inliers|points-outliers|occupancy]
//                [--save-map OUT.yaml]
//   drl_localize --dataset DIR --slam [--initial-pose "x y yaw"] [--save-map OUT.yaml]
//   drl_localize --dataset DIR --slam --dimension 3 [drl_localize_3d's options]
//
// --slam: no map; the first scan becomes the map at the initial pose (default 0 0 0), every
// accepted scan is integrated by the occupancy updater, which grows the grid as the robot
// explores (docs/map_update.md).
//
// Without --initial-pose the global stage (config global.method, default branch and bound)
// finds the first pose; it also relocalizes whenever tracking is lost.
//
// With a point-cloud map (--map MAP.pcd or MAP.ply) it is the 6 DoF program instead, for depth
// or 3D laser cloud streams: the options of drl_localize_3d (examples/localize_3d_run.hpp),
// --initial-pose "x y z roll pitch yaw".
//
// This file holds the options, the loading and the dispatch; the pipelines are compiled in
// examples/drl_localize/*.cpp, one per global stage (see localize_planar.hpp). The parts that
// need PCL (the 6 DoF program, the feature-based global stage) are in the module
// drl_localize_pcl.so, loaded only for a run that needs them (examples/pcl_parts.hpp).
//
// Exit codes: 0 success, 2 bad input (message on stderr).

// clang-format off
#include "localize_planar.hpp"  // first: see its note on EIGEN_MALLOC_ALREADY_ALIGNED
// clang-format on
#include <chrono>
#include <exception>
#include <filesystem>
#include <string>

#include "drl/adapters/yaml_config.hpp"
#include "drl/adapters/yaml_occupancy_grid.hpp"
#include "drl/pipeline/map_cache.hpp"
#include "drl/validation/grid_map_sanity.hpp"
#include "pcl_parts_loader.hpp"
#include "program_options.hpp"
#include "program_report.hpp"

namespace {

constexpr const char* kProgram = "drl_localize";

/// A point-cloud or OctoMap map (.pcd / .ply / .bt / .ot) selects the 6 DoF pipeline, whose options
/// differ: decided before parsing, from the value of --map.
bool spatialMapGiven(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    std::string map;
    if (a == "--map" && i + 1 < argc) {
      map = argv[i + 1];
    } else if (a.rfind("--map=", 0) == 0) {
      map = a.substr(6);
    } else {
      continue;
    }
    return drl::cli::isSpatialMapPath(map);
  }
  return false;
}

/// --dimension 3 selects the 6 DoF pipeline without a map (drl_localize --slam --dimension 3).
bool spatialDimensionGiven(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if ((a == "--dimension" && i + 1 < argc && std::string(argv[i + 1]) == "3") ||
        a == "--dimension=3")
      return true;
  }
  return false;
}

void addOptions(CLI::App& app, drl::examples::PlanarOptions& o) {
  app.add_option("--dataset", o.dataset, "dataset written by rosbag_to_dataset or drl_simulate")
      ->required()
      ->type_name("DIR");
  auto* map = app.add_option("--map", o.map,
                             "ROS map_server occupancy grid (a .pcd / .ply point map runs the 6 "
                             "DoF pipeline: see drl_localize_3d --help)")
                  ->type_name("FILE.yaml");
  app.add_flag("--slam", o.slam,
               "no map: start one from the first scan at --initial-pose (default 0 0 0) and "
               "build it with the occupancy updater as the robot explores")
      ->excludes(map);
  drl::cli::addRepeatable(app, "--scan-topic", o.scan_topics,
                          "laser topic (repeatable: several lasers are merged; the first one "
                          "paces the updates). Default: every topic")
      ->type_name("NAME");
  app.add_option("--base-frame", o.base_frame, "robot base frame")->capture_default_str();
  app.add_option("--odom-frame", o.odom_frame, "odometry frame")->capture_default_str();
  drl::cli::addPose(app, "--initial-pose", o.initial_pose,
                    "pose of the base in the map at the first scan; without it the global "
                    "stage finds it (global.method)");
  drl::cli::addInputFile(app, "--config", o.config, "FILE.yaml",
                         "parameters (see docs/parameters.md); unknown keys are errors");
  drl::cli::addOutputFile(app, "--trajectory", o.trajectory, "OUT.tum",
                          "accepted poses, stamped with the time they refer to");
  drl::cli::addOutputFile(app, "--diagnostics", o.diagnostics, "OUT.csv",
                          "one row per update: status, metrics, stage times");
  drl::cli::addMapUpdateMode(app, o.map_update, "scan",
                             "log-odds grid, rays clear what has gone away");
  drl::cli::addMapCache(app, o.map_cache);
  drl::cli::addOutputFile(app, "--save-map", o.save_map, "OUT.yaml",
                          "the updated map at the end, as a map_server yaml + pgm "
                          "(needs a map update)");
  app.add_flag("--odometry-only", o.odometry_only,
               "baseline: odometry from the initial pose, no registration");
  app.add_flag("--quiet", o.quiet, "no progress line");
  drl::cli::addDimension(app, {2, 3},
                         "2: 3 DoF from laser scans (default); 3: 6 DoF from clouds, the options "
                         "of drl_localize_3d (with --slam, where no map file tells)");
}

}  // namespace

int runLocalize(int argc, char** argv) {
  const auto started = std::chrono::steady_clock::now();
  if (spatialMapGiven(argc, argv) || spatialDimensionGiven(argc, argv)) {
    try {
      return drl::examples::pclParts().run_spatial_program(argc, argv);
    } catch (const drl::Error& e) {
      return drl::cli::reportBadInput(kProgram, e.what());
    }
  }
  drl::examples::PlanarOptions o;
  o.started = started;
  CLI::App app{
      "Replays a dataset through the 3 DoF localization pipeline; writes the "
      "trajectory (TUM) and per-update diagnostics (CSV).",
      kProgram};
  addOptions(app, o);
  app.footer(
      "Exit codes: 0 success, 2 bad input or an output file that could not be written (message "
      "on stderr), 1 standard output could not be written.");
  if (const auto code = drl::cli::parse(app, argc, argv)) return *code;
  try {
    drl::PlanarPipelineConfig cfg;
    if (!o.config.empty()) drl::loadPlanarConfig(o.config, cfg);
    if (o.map_cache) cfg.map.cache = *o.map_cache;
    // --slam starts from an empty map: nothing to cache.
    cfg.map.cache = o.slam ? std::string() : drl::mapCachePath(cfg.map.cache, o.map);
    if (o.slam) {
      if (!o.map_update.empty() && o.map_update != "occupancy")
        throw drl::cli::BadInput("--slam builds the map with --map-update occupancy");
      if (o.odometry_only)
        throw drl::cli::BadInput("--slam and --odometry-only exclude each other");
      o.map_update = "occupancy";
      cfg.map_update.occupancy.grow = true;
      cfg.global.method = drl::PlanarGlobalMethod::None;  // nothing to search in yet
      if (!o.initial_pose) o.initial_pose = drl::Pose2::Identity();
    } else if (o.map.empty()) {
      throw drl::cli::BadInput("--map is required (or --slam)");
    }
    if (!o.map_update.empty()) {
      cfg.map_update.mode =
          *drl::enumFromName<drl::MapUpdateMode>(o.map_update, drl::kMapUpdateModeNames);
      cfg.map_update.validate();
    }
    if (!o.save_map.empty() && cfg.map_update.mode == drl::MapUpdateMode::None)
      throw drl::cli::BadInput("--save-map needs a map update (--map-update or map_update.mode)");
    if (o.odometry_only && cfg.map_update.mode != drl::MapUpdateMode::None)
      throw drl::cli::BadInput("--odometry-only does not update the map");
    drl::cli::requireOutputDirectory(o.save_map);
    const drl::OccupancyGrid grid = o.slam ? drl::OccupancyGrid{} : drl::loadOccupancyGrid(o.map);
    // Refused here, naming the file, before the dataset is read (the localizer checks again
    // when it is made, without the name).
    if (!o.slam) {
      try {
        drl::requireSaneGridMap(grid, cfg.map.max_occupied_fraction);
      } catch (const drl::Error& e) {
        throw drl::Error("'" + o.map + "': " + e.what());
      }
    }
    // Only the lasers to replay are read (all when --scan-topic is not given).
    const drl::Dataset data = drl::readDataset(o.dataset, {o.scan_topics});
    if (o.scan_topics.empty()) {
      for (const auto& [topic, scans] : data.scans) o.scan_topics.push_back(topic);
    }
    if (o.scan_topics.empty())
      throw drl::cli::BadInput("dataset '" + o.dataset + "' has no laser scans");
    if (o.odometry_only && !o.initial_pose)
      throw drl::cli::BadInput("--odometry-only needs --initial-pose");
    if (!o.initial_pose && cfg.global.method == drl::PlanarGlobalMethod::None) {
      throw drl::cli::BadInput("--initial-pose is required when global.method is none");
    }
    switch (cfg.global.method) {
      case drl::PlanarGlobalMethod::None:
        return drl::examples::replayPlanarWithoutGlobal(o, cfg, grid, data);
      case drl::PlanarGlobalMethod::BranchAndBound:
        return drl::examples::replayPlanarBranchAndBound(o, cfg, grid, data);
      case drl::PlanarGlobalMethod::Features:
        return drl::examples::pclParts().replay_planar_features(o, cfg, grid, data);
    }
    throw drl::cli::BadInput("unknown global.method");
  } catch (const drl::Error& e) {
    return drl::cli::reportBadInput(kProgram, e.what());
  } catch (const std::exception& e) {
    return drl::cli::reportBadInput(kProgram, std::string("unexpected error: ") + e.what());
  }
}

int main(int argc, char** argv) {
  return drl::cli::finishStdout(kProgram, runLocalize(argc, argv));
}
