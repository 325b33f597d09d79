// Replays a dataset's tilting-laser scans (tools/rosbag_to_dataset output) against a 3D map in
// 6 DoF: sweeps assembled with per-beam de-skew, one Localizer update per sweep (see
// drl/replay/tilting_laser_tracking.hpp and docs/tilting_laser.md). Writes the accepted poses
// as a TUM trajectory and prints a summary: status counts, whether tracking was ever lost, time
// per update and per sweep assembly.
#include <cstdint>
#include <cstdio>
#include <drl/adapters/pcl_io.hpp>
#include <drl/eval/hand_eye_alignment.hpp>
#include <drl/eval/statistics.hpp>
#include <drl/eval/tracker_evaluation.hpp>
#include <drl/eval/trajectory_evaluation.hpp>
#include <drl/replay/dataset.hpp>
#include <drl/replay/tilting_laser_tracking.hpp>
#include <drl/replay/tracker_trajectory.hpp>
#include <drl/replay/tum_trajectory.hpp>
#include <optional>
#include <string>
#include <vector>

#include "program_options.hpp"
#include "program_report.hpp"

namespace {

constexpr const char* kProgram = "drl_track_tilting_laser";

struct Args {
  std::string dataset, map, output, csv, ground_truth;
  std::optional<drl::Pose3> initial;  // default: the ship_interior_corner start
  drl::TiltingLaserTrackingConfig config;
};

void addOptions(CLI::App& app, Args& a) {
  app.add_option("DATASET_DIR", a.dataset, "a dataset directory written by tools/rosbag_to_dataset")
      ->required()
      ->check(CLI::ExistingDirectory);
  app.add_option("MAP_CLOUD", a.map, "the 3D map (.pcd / .ply with normals)")
      ->required()
      ->check(CLI::ExistingFile);
  drl::cli::addOutputFile(app, "--output", a.output, "FILE.tum",
                          "accepted poses of the base in the map (TUM: t x y z qx qy qz qw)");
  drl::cli::addOutputFile(app, "--csv", a.csv, "FILE",
                          "one line per update: stamp, status, stage, points, inliers, rmse, "
                          "times");
  drl::cli::addPose(app, "--initial", a.initial,
                    "base pose in the map at the first sweep (m, rad) (default \"2.6 -1.0 0 0 "
                    "0 0\", the ship_interior_corner start)");
  app.add_option("--scan-topic", a.config.scan_topic)->capture_default_str()->type_name("T");
  app.add_option_function<std::string>(
         "--sweep",
         [&a](const std::string& m) {
           drl::SweepAssemblyConfig& s = a.config.sweep;
           if (m == "half") {
             s.mode = drl::SweepMode::HalfSweep;
           } else if (m == "full") {
             s.mode = drl::SweepMode::FullSweep;
             s.window = 16.0;
           } else {
             s.mode = drl::SweepMode::TimeWindow;
             s.window = 2.0;
           }
         },
         "one update per tilt stroke (half, default), per up-and-down period (full), or per "
         "time window (window)")
      ->check(CLI::IsMember({"half", "full", "window"}));
  // After --sweep, whatever the order on the command line: --sweep sets its own window.
  app.add_option("--window", a.config.sweep.window,
                 "time-window length (s) for --sweep window (default 2)")
      ->check(drl::cli::positive());
  app.add_option("--voxel", a.config.voxel, "sensor-cloud voxel leaf (m)")
      ->check(drl::cli::finite())
      ->capture_default_str();
  app.add_option("--max-points", a.config.max_points,
                 "sensor points per update after the voxel grid")
      ->check(drl::cli::positive())
      ->capture_default_str();
  drl::cli::addInputFile(
      app, "--ground-truth", a.ground_truth, "FILE.traj",
      "also score against a tracker .traj ground truth (microseconds, mm, degrees; "
      "drl/replay/tracker_trajectory.hpp): drl_evaluate's 6 DoF rigid alignment with "
      "a +-20 s time-offset search, then the same offset with a fitted marker-to-base "
      "offset (drl/eval/hand_eye_alignment.hpp)");
  app.add_flag_function(
      "--no-deskew", [&a](std::int64_t) { a.config.sweep.scan.deskew = false; },
      "place every scan with the sensor pose at its stamp (comparison)");
}

/// "name  mean .. median .. max .. unit (n = ..)" of `v` scaled by `scale`; nothing when empty.
void printStats(const char* name, const std::vector<double>& v, double scale, const char* unit) {
  if (v.empty()) return;
  const drl::eval::ErrorStatistics s = drl::eval::statistics(v);
  std::printf("  %-26s mean %8.2f  median %8.2f  max %8.2f %s (n = %zu)\n", name, scale * s.mean,
              scale * s.median, scale * s.max, unit, v.size());
}

/// One line of pose errors against the ground truth (mm, degrees).
void printErrors(const char* label, const drl::eval::ErrorStatistics& t,
                 const drl::eval::ErrorStatistics& r) {
  std::printf(
      "  %-18s translation mean %.1f std %.1f median %.1f max %.1f mm; rotation mean %.2f std "
      "%.2f median %.2f max %.2f deg\n",
      label, 1e3 * t.mean, 1e3 * t.std_dev, 1e3 * t.median, 1e3 * t.max, drl::degrees(r.mean),
      drl::degrees(r.std_dev), drl::degrees(r.median), drl::degrees(r.max));
}

}  // namespace

static int run(int argc, char** argv) {
  Args a;
  CLI::App app{
      "Replays a dataset's tilting-laser scans against a 3D map in 6 DoF: sweeps "
      "assembled with per-beam de-skew, one update per sweep; writes the accepted poses "
      "(TUM) and prints a summary.",
      kProgram};
  addOptions(app, a);
  app.footer(
      "Exit status: 0 on success, 3 when tracking was lost at least once, 2 on bad "
      "options or missing inputs, 1 on other errors.");
  if (const auto code = drl::cli::parse(app, argc, argv)) return *code;
  a.initial = a.initial.value_or(drl::makePose3(2.6, -1.0, 0.0, 0.0, 0.0, 0.0));
  drl::Dataset data;
  drl::PointCloud map;
  drl::cli::OutputFile csv;
  try {  // unreadable inputs and unwritable outputs are bad input
    data = drl::readDataset(a.dataset);
    map = drl::loadPointCloudFile(a.map);
    if (!data.scans.count(a.config.scan_topic))
      throw drl::cli::BadInput("dataset has no scan topic '" + a.config.scan_topic + "'");
    csv = drl::cli::openOutput(a.csv);
  } catch (const std::exception& e) {
    return drl::cli::reportBadInput(kProgram, e.what());
  }
  try {
    drl::TransformBuffer tf;
    data.fillTransformBuffer(tf);
    drl::TiltingLaserLocalizer loc = drl::makeTiltingLaserLocalizer(map, a.config);

    if (csv) {
      std::fprintf(csv.get(),
                   "stamp,status,stage,sweep_scans,sweep_points,points,inlier_ratio,inlier_rmse,"
                   "correction_m,correction_deg,iterations,assembly_ms,update_ms,x,y,z,roll_deg,"
                   "pitch_deg,yaw_deg\n");
    }
    drl::Trajectory estimate;
    std::vector<double> update_times, assembly_times, inlier_ratios;
    const auto summary = drl::replayTiltingLaser(
        data, tf, loc, a.config, *a.initial, [&](const drl::TiltingLaserUpdate& u) {
          const drl::UpdateReport& r = u.report;
          update_times.push_back(r.timings.total);
          assembly_times.push_back(u.assembly_seconds);
          if (r.accepted()) {
            estimate.push_back({r.stamp, r.pose});
            inlier_ratios.push_back(r.validation.inlier_ratio);
          }
          if (csv) {
            const Eigen::Vector3d rpy = drl::cli::rollPitchYaw(r.pose.linear());
            std::fprintf(csv.get(),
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
    drl::cli::closeOutput(csv, a.csv);  // complete (or an error) before the summary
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
      const drl::eval::TrackerEvaluation tracked =
          drl::eval::evaluateAgainstTracker(estimate, drl::readTrackerTrajectory(a.ground_truth),
                                            data.scans.at(a.config.scan_topic).front().stamp, 20.0);
      const drl::eval::EvaluationResult& e = tracked.rigid;
      std::printf("  ground truth: %zu scored, time offset %.3f s after the first scan\n", e.scored,
                  e.time_offset);
      printErrors("rigid alignment:", e.translation, e.rotation);
      const auto h = drl::eval::alignHandEye(tracked.estimate, tracked.tracker);
      const Eigen::Vector3d rpy = drl::cli::rollPitchYaw(h.body.linear());
      printErrors("+ marker offset:", h.translation, h.rotation);
      std::printf(
          "    (marker -> base: x %.3f y %.3f z %.3f m, roll %.1f pitch %.1f yaw %.1f deg; %d "
          "lever axes observable)\n",
          h.body.translation().x(), h.body.translation().y(), h.body.translation().z(),
          drl::degrees(rpy.x()), drl::degrees(rpy.y()), drl::degrees(rpy.z()), h.lever_axes);
    }
    return summary.ever_lost ? 3 : 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", kProgram, e.what());
    return 1;
  }
}

// The summary on standard output is part of the result: a failed write (a full disk, a closed
// pipe) is an error, never exit 0 with the output lost.
int main(int argc, char** argv) {
  return drl::cli::finishStdout("drl_track_tilting_laser", run(argc, argv));
}
