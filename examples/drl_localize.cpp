// drl_localize: replays a recorded or simulated dataset through the 3 DoF localization
// pipeline and writes the estimated trajectory (TUM) and per-update diagnostics (CSV).
//
//   drl_localize --dataset DIR --map MAP.yaml [--initial-pose "x y yaw"] [options]
//
// Without --initial-pose the global stage (config global.method, default branch and bound)
// finds the first pose; it also relocalizes whenever tracking is lost.
//
// With a point-cloud map (--map MAP.pcd or MAP.ply) it is the 6 DoF program instead, for depth
// or 3D laser cloud streams: the options of drl_localize_3d (examples/localize_3d_run.hpp),
// --initial-pose "x y z roll pitch yaw".
//
// Exit codes: 0 success, 2 bad input (message on stderr).

// Under AddressSanitizer Eigen's aligned allocator differs from the plain malloc Debian's PCL
// libraries use, and the feature-based global stage passes Eigen-allocated blocks across that
// boundary (see tests/test_pcl_global.cpp). Must precede the first Eigen include.
#if defined(__SANITIZE_ADDRESS__) && !defined(EIGEN_MALLOC_ALREADY_ALIGNED)
#define EIGEN_MALLOC_ALREADY_ALIGNED 1
#endif

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <drl/adapters/pcl_feature_global.hpp>
#include <drl/adapters/yaml_config.hpp>
#include <drl/global/branch_and_bound_2d.hpp>
#include <drl/replay/dataset.hpp>
#include <drl/adapters/yaml_occupancy_grid.hpp>
#include <drl/replay/tum_trajectory.hpp>
#include <drl/pipeline/planar_localizer.hpp>
#include <drl/replay/scan_replay.hpp>
#include <filesystem>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "localize_3d_run.hpp"

namespace {

struct Options {
  std::string dataset, map, config, trajectory, diagnostics;
  std::vector<std::string> scan_topics;
  std::string base_frame = "base_footprint";
  std::string odom_frame = "odom";
  bool have_initial_pose = false;
  double x = 0, y = 0, yaw = 0;
  bool quiet = false;
  bool odometry_only = false;  // baseline: dead reckoning from the initial pose, no registration
  double merge_window = 0.2;   // s: other lasers' scans older than this are not merged
};

void usage(std::FILE* f) {
  std::fprintf(
      f,
      "usage: drl_localize --dataset DIR --map MAP.yaml [options]\n"
      "  --dataset DIR          dataset written by rosbag_to_dataset or drl_simulate\n"
      "  --map FILE.yaml        ROS map_server occupancy grid (a .pcd / .ply point map runs\n"
      "                         the 6 DoF pipeline: see drl_localize_3d --help)\n"
      "  --scan-topic NAME      laser topic (repeatable: several lasers are merged;\n"
      "                         the first one paces the updates). Default: every topic\n"
      "  --base-frame NAME      robot base frame (default base_footprint)\n"
      "  --odom-frame NAME      odometry frame (default odom)\n"
      "  --initial-pose \"x y yaw\"  pose of the base in the map at the first scan;\n"
      "                         without it the global stage finds it (global.method)\n"
      "  --config FILE.yaml     parameters (see docs/parameters.md); unknown keys are errors\n"
      "  --trajectory OUT.tum   accepted poses, stamped with the time they refer to\n"
      "  --diagnostics OUT.csv  one row per update: status, metrics, stage times\n"
      "  --odometry-only        baseline: odometry from the initial pose, no registration\n"
      "  --quiet                no progress line\n");
}

[[noreturn]] void fail(const std::string& msg) {
  std::fprintf(stderr, "drl_localize: %s\n", msg.c_str());
  std::exit(2);
}

Options parse(int argc, char** argv) {
  Options o;
  auto value = [&](int& i) -> std::string {
    if (i + 1 >= argc) fail(std::string("option ") + argv[i] + " needs a value");
    return argv[++i];
  };
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      usage(stdout);
      std::exit(0);
    } else if (a == "--dataset") {
      o.dataset = value(i);
    } else if (a == "--map") {
      o.map = value(i);
    } else if (a == "--config") {
      o.config = value(i);
    } else if (a == "--trajectory") {
      o.trajectory = value(i);
    } else if (a == "--diagnostics") {
      o.diagnostics = value(i);
    } else if (a == "--scan-topic") {
      o.scan_topics.push_back(value(i));
    } else if (a == "--base-frame") {
      o.base_frame = value(i);
    } else if (a == "--odom-frame") {
      o.odom_frame = value(i);
    } else if (a == "--quiet") {
      o.quiet = true;
    } else if (a == "--odometry-only") {
      o.odometry_only = true;
    } else if (a == "--initial-pose") {
      std::istringstream ss(value(i));
      std::string extra;
      if (!(ss >> o.x >> o.y >> o.yaw) || (ss >> extra) || !std::isfinite(o.x) ||
          !std::isfinite(o.y) || !std::isfinite(o.yaw)) {
        fail("--initial-pose needs three finite numbers \"x y yaw\"");
      }
      o.have_initial_pose = true;
    } else {
      usage(stderr);
      fail("unknown option '" + a + "'");
    }
  }
  if (o.dataset.empty()) fail("--dataset is required (see --help)");
  if (o.map.empty()) fail("--map is required (see --help)");
  return o;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}
double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / v.size();
}
double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(p * (v.size() - 1) + 0.5))];
}

/// The feature-based global stage with the paper's descriptor for 2D scans (FPFH).
using FeatureGlobal = drl::FeatureGlobalEstimator<drl::descriptors::Fpfh>;

/// The global stage the configuration asks for, ready to be moved into the localizer.
template <class Global>
Global makeGlobal(const Options& o, const drl::PlanarPipelineConfig& cfg) {
  if constexpr (std::is_same_v<Global, FeatureGlobal>) {
    FeatureGlobal g;
    const std::string& cache = cfg.global.feature_cache;
    if (cache == "none") {
      g.config.cache_path.clear();
    } else if (cache.empty()) {
      g.config.cache_path = std::filesystem::path(o.map).replace_extension(".features").string();
    } else {
      g.config.cache_path = cache;
    }
    return g;
  } else {
    return drl::makePlanarGlobal<Global>(cfg);
  }
}

template <class L>
int run(const Options& o, const drl::PlanarPipelineConfig& cfg, const drl::OccupancyGrid& grid,
        const drl::Dataset& data) {
  using Clock = std::chrono::steady_clock;
  drl::ScanAssemblyConfig ac = cfg.assembly;
  ac.target_frame = o.base_frame;
  ac.fixed_frame = o.odom_frame;
  drl::ScanReplay replay(data, o.scan_topics, ac);
  replay.merge_window = o.merge_window;
  if (replay.size() == 0) fail("scan topic '" + o.scan_topics.front() + "' has no scans");

  const auto t_map = Clock::now();
  L localizer = drl::makePlanarLocalizer<L>(grid, cfg, makeGlobal<typename L::GlobalType>(o, cfg));
  const double map_seconds = std::chrono::duration<double>(Clock::now() - t_map).count();
  if (o.have_initial_pose) {
    localizer.setPose(drl::toPose3(drl::makePose2(o.x, o.y, o.yaw)), replay.scan(0).stamp);
  }

  std::FILE* traj = nullptr;
  std::FILE* diag = nullptr;
  if (!o.trajectory.empty() && !(traj = std::fopen(o.trajectory.c_str(), "w"))) {
    fail("cannot write '" + o.trajectory + "'");
  }
  if (!o.diagnostics.empty()) {
    if (!(diag = std::fopen(o.diagnostics.c_str(), "w")))
      fail("cannot write '" + o.diagnostics + "'");
    std::fprintf(diag,
                 "stamp,status,stage,input_flags,reject_reasons,x,y,yaw,points_in,points_filtered,"
                 "iterations,termination,correspondences,rmse,inlier_ratio,inlier_rmse,"
                 "inlier_angular_coverage,outlier_angular_dominance,correction_translation,"
                 "correction_rotation_deg,assembly_ms,filtering_ms,normals_ms,registration_ms,"
                 "validation_ms,total_ms,update_with_assembly_ms,global_ms,global_hypotheses,"
                 "global_validated,ambiguous,best_over_rival\n");
  }

  std::map<drl::Status, int> counts;
  std::optional<drl::Pose3> odom_origin;  // map <- odom for --odometry-only
  std::vector<double> total_ms, assembly_ms, filter_ms, reg_ms, val_ms, full_ms, global_ms;
  int skipped = 0, ambiguous = 0;
  std::optional<std::size_t> first_pose;  // scan index of the first accepted pose
  const bool progress = !o.quiet && isatty(fileno(stderr));
  for (std::size_t k = 0; k < replay.size(); ++k) {
    const auto t0 = Clock::now();
    drl::ReplayInput in;
    try {
      in = replay.input(k);
    } catch (const drl::TransformError& e) {
      // Scans at the very ends of a recording may lie outside the odometry's time range.
      ++skipped;
      if (!o.quiet) std::fprintf(stderr, "\ndrl_localize: scan %zu skipped: %s\n", k, e.what());
      continue;
    }
    const double stamp = in.stamp;
    const drl::Pose3& odom = in.odometry;
    const drl::PointCloud& cloud = *in.cloud;
    const double assembly = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    if (o.odometry_only) {
      if (!odom_origin)
        odom_origin = drl::toPose3(drl::makePose2(o.x, o.y, o.yaw)) * odom.inverse(Eigen::Isometry);
      if (traj) drl::writeTumLine(traj, {stamp, *odom_origin * odom});
      ++counts[drl::Status::Tracking];
      continue;
    }
    const drl::UpdateReport r = localizer.update(cloud, odom, stamp);
    const double full = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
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
    if (traj && r.accepted()) drl::writeTumLine(traj, {stamp, r.pose});
    if (diag) {
      const auto& v = r.validation;
      const auto& g = r.registration;
      std::fprintf(
          diag,
          "%.9f,%s,%s,%u,%s,%.6f,%.6f,%.6f,%u,%u,%d,%s,%u,%.6f,%.4f,%.6f,%.4f,%.4f,%.6f,%.4f,"
          "%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%u,%u,%d,%.4f\n",
          stamp, drl::toString(r.status), drl::toString(r.stage), r.input_flags,
          drl::rejectReasonsToString(v.reasons).c_str(), r.pose.translation().x(),
          r.pose.translation().y(), drl::yawOf(r.pose), r.points_in, r.points_filtered,
          g.iterations, drl::toString(g.termination), g.correspondences, g.rmse, v.inlier_ratio,
          v.inlier_rmse, v.inlier_angular_coverage, v.outlier_angular_dominance,
          v.correction_translation, drl::degrees(v.correction_rotation), assembly,
          r.timings.filtering * 1e3, r.timings.normals * 1e3, r.timings.registration * 1e3,
          r.timings.validation * 1e3, r.timings.total * 1e3, full, r.timings.global * 1e3,
          r.global.distinct, r.global.validated, r.ambiguous() ? 1 : 0,
          std::isfinite(r.global.best_over_rival) ? r.global.best_over_rival : -1.0);
    }
    if (progress && (k % 10 == 0 || k + 1 == replay.size())) {
      std::fprintf(stderr, "\r[%zu/%zu] %-10s", k + 1, replay.size(), drl::toString(r.status));
    }
  }
  if (progress) std::fprintf(stderr, "\n");
  if (traj) std::fclose(traj);
  if (diag) std::fclose(diag);

  const int updates = static_cast<int>(total_ms.size());
  const int accepted = counts[drl::Status::Tracking] + counts[drl::Status::Recovered] +
                       counts[drl::Status::Relocalized];
  struct rusage ru;
  getrusage(RUSAGE_SELF, &ru);
  std::printf("drl_localize: %d updates from %zu scans (%d skipped), map built in %.1f ms\n",
              updates, replay.size(), skipped, map_seconds * 1e3);
  std::printf(
      "  status: tracking %d, recovered %d, relocalized %d, rejected %d, lost %d, "
      "not initialized %d; pose for %.1f%% of scans\n",
      counts[drl::Status::Tracking], counts[drl::Status::Recovered],
      counts[drl::Status::Relocalized], counts[drl::Status::Rejected], counts[drl::Status::Lost],
      counts[drl::Status::NotInitialized], 100.0 * accepted / static_cast<double>(replay.size()));
  if (!o.have_initial_pose) {
    if (first_pose) {
      std::printf("  global start: first pose at scan %zu\n", *first_pose);
    } else {
      std::printf("  global start: no pose found\n");
    }
  }
  if (!global_ms.empty() || ambiguous > 0) {
    std::printf("  global stage: ran in %zu updates (median %.3f ms per update), ambiguous %d\n",
                global_ms.size(), median(global_ms), ambiguous);
  }
  std::printf("  time per update (ms)       median   mean    p95\n");
  auto row = [](const char* name, const std::vector<double>& v) {
    std::printf("    %-22s %7.3f %7.3f %7.3f\n", name, median(v), mean(v), percentile(v, 0.95));
  };
  row("assembly (de-skew)", assembly_ms);
  row("filtering", filter_ms);
  row("registration", reg_ms);
  row("validation", val_ms);
  row("update (no assembly)", total_ms);
  row("scan -> validated pose", full_ms);
  std::printf("  peak RSS: %.1f MiB\n", ru.ru_maxrss / 1024.0);
  return 0;
}

/// The objectives are compile-time policies: one pipeline type per combination.
template <class Global>
int dispatchObjectives(const Options& o, const drl::PlanarPipelineConfig& cfg,
                       const drl::OccupancyGrid& grid, const drl::Dataset& data) {
  using drl::PointToLine;
  using drl::PointToPoint;
  const bool tl = cfg.tracking.objective == drl::PlanarObjective::PointToLine;
  const bool rl = cfg.recovery.objective == drl::PlanarObjective::PointToLine;
  if (tl && rl)
    return run<drl::PlanarLocalizer<PointToLine, PointToLine, Global>>(o, cfg, grid, data);
  if (tl) return run<drl::PlanarLocalizer<PointToLine, PointToPoint, Global>>(o, cfg, grid, data);
  if (rl) return run<drl::PlanarLocalizer<PointToPoint, PointToLine, Global>>(o, cfg, grid, data);
  return run<drl::PlanarLocalizer<PointToPoint, PointToPoint, Global>>(o, cfg, grid, data);
}

}  // namespace

/// A point-cloud map (.pcd / .ply) selects the 6 DoF pipeline (examples/localize_3d_run.hpp).
bool spatialMapGiven(int argc, char** argv) {
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::strcmp(argv[i], "--map") != 0) continue;
    std::string ext = std::filesystem::path(argv[i + 1]).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return std::tolower(c); });
    return ext == ".pcd" || ext == ".ply";
  }
  return false;
}

int main(int argc, char** argv) {
  if (spatialMapGiven(argc, argv)) return drl::examples::runSpatial(argc, argv);
  try {
    Options o = parse(argc, argv);
    drl::PlanarPipelineConfig cfg;
    if (!o.config.empty()) drl::loadPlanarConfig(o.config, cfg);
    const drl::OccupancyGrid grid = drl::loadOccupancyGrid(o.map);
    const drl::Dataset data = drl::readDataset(o.dataset);
    if (o.scan_topics.empty()) {
      for (const auto& [topic, scans] : data.scans) o.scan_topics.push_back(topic);
    }
    if (o.scan_topics.empty()) fail("dataset '" + o.dataset + "' has no laser scans");
    if (o.odometry_only && !o.have_initial_pose) fail("--odometry-only needs --initial-pose");
    if (!o.have_initial_pose && cfg.global.method == drl::PlanarGlobalMethod::None) {
      fail("--initial-pose is required when global.method is none");
    }
    switch (cfg.global.method) {
      case drl::PlanarGlobalMethod::None:
        return dispatchObjectives<drl::NoStage>(o, cfg, grid, data);
      case drl::PlanarGlobalMethod::BranchAndBound:
        return dispatchObjectives<drl::BranchAndBound2D>(o, cfg, grid, data);
      case drl::PlanarGlobalMethod::Features:
        return dispatchObjectives<FeatureGlobal>(o, cfg, grid, data);
    }
    fail("unknown global.method");
  } catch (const drl::Error& e) {
    fail(e.what());
  } catch (const std::exception& e) {
    fail(std::string("unexpected error: ") + e.what());
  }
}
