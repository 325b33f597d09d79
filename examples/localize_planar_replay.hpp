#pragma once
// drl_localize's 3 DoF replay: the dataset's laser scans through the planar Localizer with a
// given global stage, the trajectory (TUM) and diagnostics (CSV) written as it goes, a summary
// printed at the end. replayPlanar<Global> is instantiated once per global stage, each in its
// own file (examples/drl_localize/global_*.cpp); the objectives (point-to-line or
// point-to-point, tracking and recovery) are chosen at run time (either_registration.hpp).

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "drl/pipeline/planar_localizer.hpp"
#include "drl/replay/scan_replay.hpp"
#include "drl/replay/tum_trajectory.hpp"
#include "either_registration.hpp"
#include "localize_diagnostics.hpp"
#include "localize_planar.hpp"  // first: see its note on EIGEN_MALLOC_ALREADY_ALIGNED
#include "program_report.hpp"

namespace drl::examples {

/// Point-to-line or point-to-point ICP, as the configuration's objective says.
using PlanarIcp = EitherRegistration<Icp2<PointToLine>, Icp2<PointToPoint>>;

template <class Global>
using PlanarReplayLocalizer =
    Localizer<PlanarMap<LookupGrid2>, PlanarPreprocessor<>, PlanarIcp, PlanarIcp, Global>;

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
  ScanReplay replay(data, o.scan_topics, ac);
  replay.merge_window = o.merge_window;
  if (replay.size() == 0)
    throw cli::BadInput("scan topic '" + o.scan_topics.front() + "' has no scans");

  const auto t_map = Clock::now();
  L localizer = makePlanarLocalizer<L>(grid, cfg, std::move(global));
  localizer.tracking.useFirst(cfg.tracking.objective == PlanarObjective::PointToLine);
  localizer.recovery.useFirst(cfg.recovery.objective == PlanarObjective::PointToLine);
  const double map_ms = ms(t_map, Clock::now());
  if (o.initial_pose) localizer.setPose(toPose3(*o.initial_pose), replay.scan(0).stamp);

  const cli::OutputFile traj = cli::openOutput(o.trajectory);
  const cli::OutputFile diag = cli::openOutput(o.diagnostics);
  if (diag) writePlanarDiagnosticsHeader(diag.get());

  std::map<Status, int> counts;
  std::optional<Pose3> odom_origin;  // map <- odom for --odometry-only
  std::vector<double> total_ms, assembly_ms, filter_ms, reg_ms, val_ms, full_ms, global_ms;
  int skipped = 0, ambiguous = 0;
  std::optional<std::size_t> first_pose;  // scan index of the first accepted pose
  const bool progress = !o.quiet && isatty(fileno(stderr));
  for (std::size_t k = 0; k < replay.size(); ++k) {
    const auto t0 = Clock::now();
    ReplayInput in;
    try {
      in = replay.input(k);
    } catch (const TransformError& e) {
      // Scans at the very ends of a recording may lie outside the odometry's time range.
      ++skipped;
      if (!o.quiet) std::fprintf(stderr, "\ndrl_localize: scan %zu skipped: %s\n", k, e.what());
      continue;
    }
    const double assembly = ms(t0, Clock::now());
    if (o.odometry_only) {
      if (!odom_origin)
        odom_origin = toPose3(*o.initial_pose) * in.odometry.inverse(Eigen::Isometry);
      if (traj) writeTumLine(traj.get(), {in.stamp, *odom_origin * in.odometry});
      ++counts[Status::Tracking];
      continue;
    }
    const UpdateReport r = localizer.update(*in.cloud, in.odometry, in.stamp);
    const double full = ms(t0, Clock::now());
    ++counts[r.status];
    if (r.ambiguous()) ++ambiguous;
    if (r.accepted() && !first_pose) first_pose = k;
    if (r.global.ran) global_ms.push_back(r.timings.total * 1e3);
    total_ms.push_back(r.timings.total * 1e3);
    assembly_ms.push_back(assembly);
    full_ms.push_back(full);
    filter_ms.push_back(r.timings.filtering * 1e3);
    reg_ms.push_back(r.timings.registration * 1e3);
    val_ms.push_back(r.timings.validation * 1e3);
    if (traj && r.accepted()) writeTumLine(traj.get(), {in.stamp, r.pose});
    if (diag) writePlanarDiagnosticsRow(diag.get(), in.stamp, r, assembly, full);
    if (progress && (k % 10 == 0 || k + 1 == replay.size())) {
      std::fprintf(stderr, "\r[%zu/%zu] %-10s", k + 1, replay.size(), toString(r.status));
    }
  }
  if (progress) std::fprintf(stderr, "\n");

  const int accepted =
      counts[Status::Tracking] + counts[Status::Recovered] + counts[Status::Relocalized];
  std::printf("drl_localize: %zu updates from %zu scans (%d skipped), map built in %.1f ms\n",
              total_ms.size(), replay.size(), skipped, map_ms);
  std::printf(
      "  status: tracking %d, recovered %d, relocalized %d, rejected %d, lost %d, "
      "not initialized %d; pose for %.1f%% of scans\n",
      counts[Status::Tracking], counts[Status::Recovered], counts[Status::Relocalized],
      counts[Status::Rejected], counts[Status::Lost], counts[Status::NotInitialized],
      100.0 * accepted / static_cast<double>(replay.size()));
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
  cli::printTimeHeader();
  cli::printTimeRow("assembly (de-skew)", assembly_ms);
  cli::printTimeRow("filtering", filter_ms);
  cli::printTimeRow("registration", reg_ms);
  cli::printTimeRow("validation", val_ms);
  cli::printTimeRow("update (no assembly)", total_ms);
  cli::printTimeRow("scan -> validated pose", full_ms);
  std::printf("  peak RSS: %.1f MiB\n", cli::peakRssMiB());
  return 0;
}

}  // namespace drl::examples
