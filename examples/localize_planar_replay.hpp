#pragma once
// drl_localize's 3 DoF replay: the dataset's laser scans through the planar Localizer with a
// given global stage, the trajectory (TUM) and diagnostics (CSV) written as it goes, a summary
// printed at the end. replayPlanar<Global> is instantiated once per global stage, each in its
// own file (examples/drl_localize/global_*.cpp); the objectives (point-to-line or
// point-to-point, tracking and recovery) and the map update (none, point integration or
// occupancy) are chosen at run time (drl/compiled/configured_planar_localizers.hpp).

// clang-format off
#include "localize_planar.hpp"  // first: see its note on EIGEN_MALLOC_ALREADY_ALIGNED
// clang-format on
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "drl/compiled/configured_planar_localizers.hpp"
#include "drl/io/map_server_writer.hpp"
#include "drl/mapping/planar_map_updater.hpp"
#include "drl/mapping/slam_seed_grid.hpp"
#include "drl/replay/scan_replay.hpp"
#include "drl/replay/tum_trajectory.hpp"
#include "localize_recorder.hpp"

namespace drl::examples {

template <class Global>
using PlanarReplayLocalizer = ConfiguredPlanarLocalizer<Global>;

/// The whole replay with global stage `global` (moved into the localizer); returns 0.
template <class Global>
int replayPlanar(const PlanarOptions& o, const PlanarPipelineConfig& cfg, const OccupancyGrid& grid,
                 const Dataset& data, Global global) {
  using Clock = std::chrono::steady_clock;
  using L = PlanarReplayLocalizer<Global>;
  const auto ms = [](Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double, std::milli>(b - a).count();
  };
  ScanAssemblyConfig ac = cfg.assembly;
  ac.target_frame = o.base_frame;
  ac.fixed_frame = o.odom_frame;
  // map_update.no_return_range: the assembler places the ends of the beams that returned
  // nothing, the occupancy updater clears along them.
  if (cfg.map_update.mode == MapUpdateMode::Occupancy)
    ac.no_return_range = static_cast<float>(cfg.map_update.occupancy.no_return_range);
  ScanReplay replay(data, o.scan_topics, ac);
  replay.merge_window = o.merge_window;
  if (replay.size() == 0)
    throw cli::BadInput("scan topic '" + o.scan_topics.front() + "' has no scans");

  const auto t_map = Clock::now();
  // --slam: the first scan that can be assembled becomes the map, at the initial pose.
  OccupancyGrid seed;
  if (o.slam) {
    for (std::size_t k = 0; k < replay.size() && seed.cells.empty(); ++k) {
      try {
        seed = slamSeedGrid(replay.input(k).cloud->points, *o.initial_pose,
                            cfg.map_update.slam_resolution);
      } catch (const TransformError&) {
      }
    }
    if (seed.cells.empty()) throw cli::BadInput("--slam: no scan could be assembled");
  }
  MapCacheReport cache;
  L localizer = makeConfiguredPlanarLocalizer(o.slam ? seed : grid, cfg, std::move(global), &cache);
  const double map_ms = ms(t_map, Clock::now());
  warnAboutMapCache("drl_localize", cache);
  if (o.initial_pose) localizer.setPose(toPose3(*o.initial_pose), replay.scan(0).stamp);

  ReplayRecorder rec({"drl_localize", "scans", "assembly (de-skew)", "update (no assembly)",
                      "scan -> validated pose", Diagnostics::Planar},
                     replay.size(), o.quiet, o.trajectory, o.diagnostics);
  std::optional<Pose3> odom_origin;  // map <- odom for --odometry-only
  std::vector<double> global_ms;
  int ambiguous = 0;
  std::optional<std::size_t> first_pose;  // scan index of the first accepted pose
  std::optional<double> startup_ms;       // main() to the end of the first update
  for (std::size_t k = 0; k < replay.size(); ++k) {
    const auto t0 = Clock::now();
    ReplayInput in;
    try {
      in = replay.input(k);
    } catch (const TransformError& e) {
      rec.skip(k, e.what());  // scans at the very ends of a recording may lie outside the odometry
      continue;
    }
    const double assembly = ms(t0, Clock::now());
    if (o.odometry_only) {
      if (!odom_origin)
        odom_origin = toPose3(*o.initial_pose) * in.odometry.inverse(Eigen::Isometry);
      rec.pose(in.stamp, *odom_origin * in.odometry);
      continue;
    }
    localizer.map_updater.setNoReturnBeams(*in.no_return_ends);
    const UpdateReport r = localizer.update(*in.cloud, in.odometry, in.stamp);
    if (!startup_ms) startup_ms = ms(o.started, Clock::now());
    if (r.ambiguous()) ++ambiguous;
    if (r.accepted() && !first_pose) first_pose = k;
    if (r.global.ran) global_ms.push_back(r.timings.total * 1e3);
    rec.update(k, in.stamp, r, assembly, ms(t0, Clock::now()));
  }
  rec.finish();
  // The updated map is written before the summary, so a failed write is the program's error.
  if (!o.save_map.empty())
    writeOccupancyGrid(localizer.map_updater.currentGrid(localizer.map()), o.save_map);

  rec.printCounts(map_ms, cache, startup_ms);
  if (!o.initial_pose) {
    if (first_pose) {
      std::printf("  global start: first pose at scan %zu\n", *first_pose);
    } else {
      std::printf("  global start: no pose found\n");
    }
  }
  if (!global_ms.empty() || ambiguous > 0) {
    std::printf("  global stage: ran in %zu updates (median %.3f ms per update), ambiguous %d\n",
                global_ms.size(), global_ms.empty() ? 0.0 : eval::statistics(global_ms).median,
                ambiguous);
  }
  if (cfg.map_update.mode != MapUpdateMode::None) {
    std::printf("  map update (%s): ", mapUpdateModeName(cfg.map_update.mode));
    if (const OccupancyGridUpdater* occupancy = localizer.map_updater.occupancy()) {
      std::printf("%llu cells became occupied, %llu free",
                  static_cast<unsigned long long>(occupancy->cellsAdded()),
                  static_cast<unsigned long long>(occupancy->cellsCleared()));
    } else {
      std::printf("%llu points added",
                  static_cast<unsigned long long>(localizer.map_updater.pointsAdded()));
    }
    std::printf("; the map has %zu points%s%s\n", localizer.map().points.size(),
                o.save_map.empty() ? "" : ", saved to ", o.save_map.c_str());
    if (o.slam) {
      const OccupancyGrid& built = localizer.map_updater.occupancy()->grid();
      std::printf("  slam: map of %d x %d cells of %.3f m (started at %d x %d)\n", built.width,
                  built.height, built.resolution, seed.width, seed.height);
    }
  }
  rec.printTimes();
  return 0;
}

}  // namespace drl::examples
