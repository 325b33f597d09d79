// Replays a dataset's tilting-laser scans (tools/rosbag_to_dataset output) against a 3D map in
// 6 DoF: sweeps assembled with per-beam de-skew, one Localizer update per sweep (see
// drl/replay/tilting_laser_tracking.hpp and docs/tilting_laser.md). Writes the accepted poses
// as a TUM trajectory and prints a summary: status counts, whether tracking was ever lost, time
// per update and per sweep assembly.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <drl/adapters/pcl_io.hpp>
#include <drl/eval/hand_eye_alignment.hpp>
#include <drl/eval/trajectory_evaluation.hpp>
#include <drl/replay/dataset.hpp>
#include <drl/replay/tracker_trajectory.hpp>
#include <drl/replay/tum_trajectory.hpp>
#include <drl/replay/tilting_laser_tracking.hpp>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

namespace {

const char* kUsage = R"(usage: drl_track_tilting_laser [options] DATASET_DIR MAP_CLOUD
  DATASET_DIR            a dataset directory written by tools/rosbag_to_dataset
  MAP_CLOUD              the 3D map (.pcd / .ply with normals)
options:
  --output FILE.tum      accepted poses of the base in the map (TUM: t x y z qx qy qz qw)
  --csv FILE             one line per update: stamp, status, stage, points, inliers, rmse, times
  --initial "x y z roll pitch yaw"   base pose in the map at the first sweep (m, rad)
                         (default "2.6 -1.0 0 0 0 0", the ship_interior_corner start)
  --scan-topic T         default /guardian/laser_tilt_front
  --sweep half|full|window   one update per tilt stroke (default), per up-and-down period,
                         or per time window
  --window S             time-window length (s) for --sweep window (default 2)
  --voxel M              sensor-cloud voxel leaf (m, default 0.05)
  --max-points N         sensor points per update after the voxel grid (default 1500)
  --ground-truth FILE.traj   also score against a tracker .traj ground truth (microseconds,
                         mm, degrees; drl/replay/tracker_trajectory.hpp): drl_evaluate's 6 DoF
                         rigid alignment with a +-20 s time-offset search, then the same
                         offset with a fitted marker-to-base offset (drl/eval/hand_eye_alignment.hpp)
  --no-deskew            place every scan with the sensor pose at its stamp (comparison)
  --help
)";

struct Args {
  std::string dataset, map, output, csv, ground_truth;
  drl::Pose3 initial = drl::makePose3(2.6, -1.0, 0.0, 0.0, 0.0, 0.0);
  drl::TiltingLaserTrackingConfig config;
};

[[noreturn]] void usage(const std::string& error) {
  std::cerr << "drl_track_tilting_laser: " << error << "\n" << kUsage;
  std::exit(2);
}

double parseNumber(const std::string& s, const std::string& what) {
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end == s.c_str() || *end != '\0' || !std::isfinite(v))
    usage(what + ": '" + s + "' is not a number");
  return v;
}

Args parse(int argc, char** argv) {
  Args a;
  std::vector<std::string> positional;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) usage(arg + " needs a value");
      return argv[++i];
    };
    if (arg == "--help" || arg == "-h") {
      std::cout << kUsage;
      std::exit(0);
    } else if (arg == "--output") {
      a.output = value();
    } else if (arg == "--csv") {
      a.csv = value();
    } else if (arg == "--initial") {
      std::istringstream ss(value());
      double v[6];
      for (double& x : v) {
        if (!(ss >> x) || !std::isfinite(x))
          usage("--initial needs six numbers \"x y z roll pitch yaw\"");
      }
      a.initial = drl::makePose3(v[0], v[1], v[2], v[3], v[4], v[5]);
    } else if (arg == "--scan-topic") {
      a.config.scan_topic = value();
    } else if (arg == "--sweep") {
      const std::string m = value();
      if (m == "half") {
        a.config.sweep.mode = drl::SweepMode::HalfSweep;
      } else if (m == "full") {
        a.config.sweep.mode = drl::SweepMode::FullSweep;
        a.config.sweep.window = 16.0;
      } else if (m == "window") {
        a.config.sweep.mode = drl::SweepMode::TimeWindow;
        a.config.sweep.window = 2.0;
      } else {
        usage("--sweep: '" + m + "' is not half, full or window");
      }
    } else if (arg == "--window") {
      a.config.sweep.window = parseNumber(value(), "--window");
    } else if (arg == "--voxel") {
      a.config.voxel = static_cast<float>(parseNumber(value(), "--voxel"));
    } else if (arg == "--max-points") {
      const double n = parseNumber(value(), "--max-points");
      if (!(n >= 1)) usage("--max-points must be positive");
      a.config.max_points = static_cast<std::size_t>(n);
    } else if (arg == "--ground-truth") {
      a.ground_truth = value();
    } else if (arg == "--no-deskew") {
      a.config.sweep.scan.deskew = false;
    } else if (arg.rfind("--", 0) == 0) {
      usage("unknown option " + arg);
    } else {
      positional.push_back(arg);
    }
  }
  if (positional.size() != 2) usage("expected DATASET_DIR and MAP_CLOUD");
  a.dataset = positional[0];
  a.map = positional[1];
  return a;
}

/// ZYX Euler angles (roll, pitch, yaw) of a rotation, makePose3's convention.
Eigen::Vector3d rollPitchYaw(const Eigen::Matrix3d& r) {
  return {std::atan2(r(2, 1), r(2, 2)), std::asin(std::clamp(-r(2, 0), -1.0, 1.0)),
          std::atan2(r(1, 0), r(0, 0))};
}

void printStats(const char* name, std::vector<double> v, double scale, const char* unit) {
  if (v.empty()) return;
  std::sort(v.begin(), v.end());
  double sum = 0;
  for (double x : v) sum += x;
  std::printf("  %-26s mean %8.2f  median %8.2f  max %8.2f %s (n = %zu)\n", name,
              scale * sum / static_cast<double>(v.size()), scale * v[v.size() / 2],
              scale * v.back(), unit, v.size());
}

}  // namespace

int main(int argc, char** argv) {
  const Args a = parse(argc, argv);
  try {
    const drl::Dataset data = drl::readDataset(a.dataset);
    drl::TransformBuffer tf;
    data.fillTransformBuffer(tf);
    const drl::PointCloud map = drl::loadPointCloudFile(a.map);
    drl::TiltingLaserLocalizer loc = drl::makeTiltingLaserLocalizer(map, a.config);

    std::FILE* csv = nullptr;
    if (!a.csv.empty()) {
      csv = std::fopen(a.csv.c_str(), "w");
      if (!csv) throw drl::Error("cannot write '" + a.csv + "'");
      std::fprintf(csv,
                   "stamp,status,stage,sweep_scans,sweep_points,points,inlier_ratio,inlier_rmse,"
                   "correction_m,correction_deg,iterations,assembly_ms,update_ms,x,y,z,roll_deg,"
                   "pitch_deg,yaw_deg\n");
    }
    drl::Trajectory estimate;
    std::vector<double> update_times, assembly_times, inlier_ratios;
    const auto summary = drl::replayTiltingLaser(
        data, tf, loc, a.config, a.initial, [&](const drl::TiltingLaserUpdate& u) {
          const drl::UpdateReport& r = u.report;
          update_times.push_back(r.timings.total);
          assembly_times.push_back(u.assembly_seconds);
          if (r.accepted()) {
            estimate.push_back({r.stamp, r.pose});
            inlier_ratios.push_back(r.validation.inlier_ratio);
          }
          if (csv) {
            const Eigen::Vector3d rpy = rollPitchYaw(r.pose.linear());
            std::fprintf(csv,
                         "%.6f,%s,%s,%zu,%zu,%u,%.4f,%.5f,%.4f,%.3f,%d,%.3f,%.3f,%.4f,%.4f,%.4f,%."
                         "3f,%.3f,%.3f\n",
                         r.stamp, drl::toString(r.status), drl::toString(r.stage), u.sweep_scans,
                         u.sweep_points, r.points_filtered, r.validation.inlier_ratio,
                         r.validation.inlier_rmse, r.validation.correction_translation,
                         drl::degrees(r.validation.correction_rotation), r.registration.iterations,
                         1e3 * u.assembly_seconds, 1e3 * r.timings.total, r.pose.translation().x(),
                         r.pose.translation().y(), r.pose.translation().z(), drl::degrees(rpy.x()),
                         drl::degrees(rpy.y()), drl::degrees(rpy.z()));
          }
        });
    if (csv) std::fclose(csv);
    if (!a.output.empty()) drl::writeTumTrajectory(a.output, estimate);

    std::printf("drl_track_tilting_laser: %s against %s (%zu map points)\n", a.dataset.c_str(),
                a.map.c_str(), map.size());
    std::printf("  scans %zu (%zu not covered by the transforms), sweeps %zu\n", summary.scans,
                summary.scans_skipped, summary.sweeps);
    std::printf(
        "  status: tracking %zu, recovered %zu, relocalized %zu, rejected %zu, lost %zu, not "
        "initialized %zu\n",
        summary.counts[0], summary.counts[1], summary.counts[2], summary.counts[3],
        summary.counts[4], summary.counts[5]);
    std::printf("  %s\n", summary.ever_lost ? "LOST at least once" : "never lost");
    printStats("time per update", update_times, 1e3, "ms");
    printStats("assembly per sweep", assembly_times, 1e3, "ms");
    if (summary.scans > summary.scans_skipped) {
      std::printf("  assembly per scan          mean %8.3f ms\n",
                  1e3 * summary.assembly_seconds /
                      static_cast<double>(summary.scans - summary.scans_skipped));
    }
    printStats("inlier ratio (accepted)", inlier_ratios, 100.0, "%");
    if (!a.output.empty())
      std::printf("  wrote %zu poses to %s\n", estimate.size(), a.output.c_str());
    if (!a.ground_truth.empty()) {
      // The tracker's clock origin is unknown: start it at the first scan, search +-20 s.
      drl::Trajectory gt = drl::readTrackerTrajectory(a.ground_truth);
      const double shift = data.scans.at(a.config.scan_topic).front().stamp - gt.front().stamp;
      for (auto& p : gt) p.stamp += shift;
      drl::eval::EvaluationOptions opt;
      opt.mode = drl::eval::ErrorMode::Full6Dof;
      opt.align = true;
      opt.search_time_offset = 20.0;
      const auto e = drl::eval::evaluate(estimate, gt, opt);
      std::printf("  ground truth: %zu scored, time offset %.3f s after the first scan\n", e.scored,
                  e.time_offset);
      std::printf(
          "  rigid alignment:   translation mean %.1f std %.1f median %.1f max %.1f mm; "
          "rotation mean %.2f std %.2f median %.2f max %.2f deg\n",
          1e3 * e.translation.mean, 1e3 * e.translation.std_dev, 1e3 * e.translation.median,
          1e3 * e.translation.max, drl::degrees(e.rotation.mean), drl::degrees(e.rotation.std_dev),
          drl::degrees(e.rotation.median), drl::degrees(e.rotation.max));
      std::vector<drl::Pose3> est, ref;
      const auto assoc = drl::eval::detail::associate(estimate, drl::eval::sortedByStamp(gt),
                                                      e.time_offset, opt.max_gt_gap);
      for (std::size_t k = 0; k < assoc.estimate_index.size(); ++k) {
        est.push_back(estimate[assoc.estimate_index[k]].pose);
        ref.push_back(assoc.ground_truth[k]);
      }
      const auto h = drl::eval::alignHandEye(est, ref);
      const Eigen::Vector3d rpy = rollPitchYaw(h.body.linear());
      std::printf(
          "  + marker offset:   translation mean %.1f std %.1f median %.1f max %.1f mm; "
          "rotation mean %.2f std %.2f median %.2f max %.2f deg\n",
          1e3 * h.translation.mean, 1e3 * h.translation.std_dev, 1e3 * h.translation.median,
          1e3 * h.translation.max, drl::degrees(h.rotation.mean), drl::degrees(h.rotation.std_dev),
          drl::degrees(h.rotation.median), drl::degrees(h.rotation.max));
      std::printf(
          "    (marker -> base: x %.3f y %.3f z %.3f m, roll %.1f pitch %.1f yaw %.1f deg; %d "
          "lever axes observable)\n",
          h.body.translation().x(), h.body.translation().y(), h.body.translation().z(),
          drl::degrees(rpy.x()), drl::degrees(rpy.y()), drl::degrees(rpy.z()), h.lever_axes);
    }
    return summary.ever_lost ? 3 : 0;
  } catch (const std::exception& e) {
    std::cerr << "drl_track_tilting_laser: " << e.what() << "\n";
    return 1;
  }
}
