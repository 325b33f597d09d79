#pragma once
// The 6 DoF replay of drl_localize: a dataset's depth / 3D cloud stream through the ready-made
// SpatialLocalizer against a PCD / PLY point map. runSpatial(argc, argv) is the whole program
// (options, replay, outputs, summary), callable from another translation unit so drl_localize
// can dispatch to it for .pcd / .ply maps; drl_localize_3d.cpp is a thin main around it.
//
//   drl_localize_3d --dataset DIR --map MAP.pcd|.ply --initial-pose "x y z roll pitch yaw"
//                   [--cloud-topic NAME] [--base-frame NAME] [--odom-frame NAME]
//                   [--config FILE.yaml] [--trajectory OUT.tum] [--diagnostics OUT.csv] [--quiet]
//
// Frames: each cloud is in its own frame_id; the sensor pose in the base frame comes from the
// dataset's transforms at the cloud's stamp and is applied inside the preprocessing pass (only
// the points that survive the stride are transformed). Odometry: the base pose in the odometry
// frame from the same transforms when the dataset has it, otherwise none (constant-position
// prediction, as for a hand-held camera).
//
// Exit codes: 0 success, 2 bad input (message on stderr). Prefix of messages: the program name
// given in argv[0]'s base name.

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <drl/adapters/pcl_io.hpp>
#include <drl/adapters/yaml_spatial_config.hpp>
#include <drl/replay/dataset.hpp>
#include <drl/replay/tum_trajectory.hpp>
#include <drl/pipeline/spatial_localizer.hpp>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace drl::examples {

namespace spatial_detail {

struct Options {
  std::string program = "drl_localize_3d";
  std::string dataset, map, config, trajectory, diagnostics, cloud_topic;
  std::string base_frame = "camera_link";
  std::string odom_frame = "odom";
  bool have_initial_pose = false;
  Pose3 initial = Pose3::Identity();
  bool quiet = false;
};

/// Bad input: thrown by the parser and the run, turned into exit code 2 by runSpatial.
struct BadInput {
  std::string message;
};

inline void usage(std::FILE* f, const std::string& program) {
  std::fprintf(
      f,
      "usage: %s --dataset DIR --map MAP.pcd|.ply --initial-pose \"x y z roll pitch yaw\" "
      "[options]\n"
      "  --dataset DIR          dataset with a cloud stream (drl_simulate_depth, "
      "rosbag_to_dataset)\n"
      "  --map FILE             point map, .pcd or .ply (normals used when present)\n"
      "  --initial-pose \"x y z roll pitch yaw\"  base pose in the map at the first cloud (m, "
      "rad)\n"
      "  --cloud-topic NAME     cloud stream to replay (default: the only one)\n"
      "  --base-frame NAME      robot / camera base frame (default camera_link)\n"
      "  --odom-frame NAME      odometry frame, used when the dataset has it (default odom)\n"
      "  --config FILE.yaml     parameters (examples/config/spatial_default.yaml); unknown keys "
      "are errors\n"
      "  --trajectory OUT.tum   accepted poses of the base in the map\n"
      "  --diagnostics OUT.csv  one row per update: status, metrics, stage times\n"
      "  --quiet                no progress line\n",
      program.c_str());
}

inline Options parse(int argc, char** argv) {
  Options o;
  if (argc > 0 && argv[0]) o.program = std::filesystem::path(argv[0]).filename().string();
  auto value = [&](int& i) -> std::string {
    if (i + 1 >= argc) throw BadInput{std::string("option ") + argv[i] + " needs a value"};
    return argv[++i];
  };
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      usage(stdout, o.program);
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
    } else if (a == "--cloud-topic") {
      o.cloud_topic = value(i);
    } else if (a == "--base-frame") {
      o.base_frame = value(i);
    } else if (a == "--odom-frame") {
      o.odom_frame = value(i);
    } else if (a == "--quiet") {
      o.quiet = true;
    } else if (a == "--initial-pose") {
      std::istringstream ss(value(i));
      double v[6];
      std::string extra;
      bool ok = true;
      for (double& x : v) ok = ok && static_cast<bool>(ss >> x) && std::isfinite(x);
      if (!ok || (ss >> extra)) {
        throw BadInput{"--initial-pose needs six finite numbers \"x y z roll pitch yaw\" (m, rad)"};
      }
      o.initial = makePose3(v[0], v[1], v[2], v[3], v[4], v[5]);
      o.have_initial_pose = true;
    } else {
      usage(stderr, o.program);
      throw BadInput{"unknown option '" + a + "'"};
    }
  }
  if (o.dataset.empty()) throw BadInput{"--dataset is required (see --help)"};
  if (o.map.empty()) throw BadInput{"--map is required (see --help)"};
  std::string ext = std::filesystem::path(o.map).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  if (ext != ".pcd" && ext != ".ply")
    throw BadInput{"--map must be a .pcd or .ply point map, got '" + o.map + "'"};
  if (!o.have_initial_pose) {
    throw BadInput{
        "--initial-pose is required: 6 DoF global localization without a prior is not available "
        "yet"};
  }
  return o;
}

inline double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}
inline double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}
inline double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1,
                    static_cast<std::size_t>(p * static_cast<double>(v.size() - 1) + 0.5))];
}

template <class L>
int replay(const Options& o, const SpatialPipelineConfig& cfg, const PointCloud& map_cloud,
           const Dataset& data, const std::string& topic) {
  using Clock = std::chrono::steady_clock;
  const std::vector<CloudFrame>& frames = data.clouds.at(topic);
  TransformBuffer tf;
  data.fillTransformBuffer(tf);
  const auto same = [](const std::string& a, const std::string& b) {
    return TransformBuffer::normalize(a) == TransformBuffer::normalize(b);
  };
  if (!same(frames.front().frame_id, o.base_frame) && !tf.hasFrame(o.base_frame)) {
    throw BadInput{"base frame '" + o.base_frame +
                   "' is not in the dataset's transforms (clouds are in '" +
                   frames.front().frame_id + "'; see --base-frame)"};
  }
  const bool have_odom = tf.hasFrame(o.odom_frame);

  const auto t_map = Clock::now();
  L localizer = makeSpatialLocalizer<L>(map_cloud, cfg);
  const double map_ms = std::chrono::duration<double, std::milli>(Clock::now() - t_map).count();
  localizer.setPose(o.initial, frames.front().stamp);

  std::FILE* traj = nullptr;
  std::FILE* diag = nullptr;
  if (!o.trajectory.empty() && !(traj = std::fopen(o.trajectory.c_str(), "w")))
    throw BadInput{"cannot write '" + o.trajectory + "'"};
  if (!o.diagnostics.empty()) {
    if (!(diag = std::fopen(o.diagnostics.c_str(), "w")))
      throw BadInput{"cannot write '" + o.diagnostics + "'"};
    std::fprintf(diag,
                 "stamp,status,stage,input_flags,reject_reasons,x,y,z,roll,pitch,yaw,points_in,"
                 "points_filtered,"
                 "iterations,termination,correspondences,rmse,inlier_ratio,inlier_rmse,correction_"
                 "translation,"
                 "correction_rotation_deg,load_ms,filtering_ms,registration_ms,validation_ms,"
                 "global_ms,total_ms,"
                 "cloud_to_pose_ms\n");
  }

  std::map<Status, int> counts;
  std::vector<double> load_ms, filter_ms, reg_ms, val_ms, total_ms, full_ms;
  StampedCloud cloud;
  int skipped = 0;
  const bool progress = !o.quiet && isatty(fileno(stderr));
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const auto t0 = Clock::now();
    data.loadCloud(topic, k, cloud);
    const auto t1 = Clock::now();
    Pose3 odom = Pose3::Identity();
    try {
      localizer.preprocess.setSensorPose(
          same(cloud.frame_id, o.base_frame)
              ? Pose3::Identity()
              : tf.lookup(o.base_frame, cloud.frame_id, cloud.stamp));
      if (have_odom) odom = tf.lookup(o.odom_frame, o.base_frame, cloud.stamp);
    } catch (const TransformError& e) {
      ++skipped;  // clouds at the very ends of a recording may lie outside the tf range
      if (!o.quiet)
        std::fprintf(stderr, "\n%s: cloud %zu skipped: %s\n", o.program.c_str(), k, e.what());
      continue;
    }
    const UpdateReport r = localizer.update(cloud.cloud, odom, cloud.stamp);
    const double full = std::chrono::duration<double, std::milli>(Clock::now() - t1).count();
    ++counts[r.status];
    load_ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    filter_ms.push_back(r.timings.filtering * 1e3);
    reg_ms.push_back(r.timings.registration * 1e3);
    val_ms.push_back(r.timings.validation * 1e3);
    total_ms.push_back(r.timings.total * 1e3);
    full_ms.push_back(full);
    if (traj && r.accepted()) writeTumLine(traj, {cloud.stamp, r.pose});
    if (diag) {
      const auto& v = r.validation;
      const auto& g = r.registration;
      const Eigen::Vector3d p = r.pose.translation();
      const Eigen::Vector3d rpy = r.pose.linear().eulerAngles(2, 1, 0);  // yaw, pitch, roll
      std::fprintf(
          diag,
          "%.9f,%s,%s,%u,%s,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%u,%u,%d,%s,%u,%.6f,%.4f,%.6f,%.6f,%.4f,"
          "%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f\n",
          cloud.stamp, toString(r.status), toString(r.stage), r.input_flags,
          rejectReasonsToString(v.reasons).c_str(), p.x(), p.y(), p.z(), rpy[2], rpy[1], rpy[0],
          r.points_in, r.points_filtered, g.iterations, toString(g.termination), g.correspondences,
          g.rmse, v.inlier_ratio, v.inlier_rmse, v.correction_translation,
          degrees(v.correction_rotation), load_ms.back(), r.timings.filtering * 1e3,
          r.timings.registration * 1e3, r.timings.validation * 1e3, r.timings.global * 1e3,
          r.timings.total * 1e3, full);
    }
    if (progress && (k % 10 == 0 || k + 1 == frames.size())) {
      std::fprintf(stderr, "\r[%zu/%zu] %-12s", k + 1, frames.size(), toString(r.status));
    }
  }
  if (progress) std::fprintf(stderr, "\n");
  if (traj) std::fclose(traj);
  if (diag) std::fclose(diag);

  const int updates = static_cast<int>(total_ms.size());
  const int accepted =
      counts[Status::Tracking] + counts[Status::Recovered] + counts[Status::Relocalized];
  struct rusage ru;
  getrusage(RUSAGE_SELF, &ru);
  std::printf("%s: %d updates from %zu clouds (%d skipped), map built in %.1f ms\n",
              o.program.c_str(), updates, frames.size(), skipped, map_ms);
  std::printf(
      "  status: tracking %d, recovered %d, relocalized %d, rejected %d, lost %d; pose for %.1f%% "
      "of clouds\n",
      counts[Status::Tracking], counts[Status::Recovered], counts[Status::Relocalized],
      counts[Status::Rejected], counts[Status::Lost],
      100.0 * accepted / static_cast<double>(frames.size()));
  std::printf("  time per update (ms)       median   mean    p95\n");
  auto row = [](const char* name, const std::vector<double>& v) {
    std::printf("    %-22s %7.3f %7.3f %7.3f\n", name, median(v), mean(v), percentile(v, 0.95));
  };
  row("cloud file read", load_ms);
  row("filtering", filter_ms);
  row("registration", reg_ms);
  row("validation", val_ms);
  row("update", total_ms);
  row("cloud -> validated pose", full_ms);
  std::printf("  peak RSS: %.1f MiB\n", static_cast<double>(ru.ru_maxrss) / 1024.0);
  return 0;
}

}  // namespace spatial_detail

/// The whole drl_localize_3d program; returns the exit code (0, or 2 on bad input).
inline int runSpatial(int argc, char** argv) {
  std::string program = "drl_localize_3d";
  if (argc > 0 && argv[0]) program = std::filesystem::path(argv[0]).filename().string();
  try {
    const spatial_detail::Options o = spatial_detail::parse(argc, argv);
    SpatialPipelineConfig cfg;
    if (!o.config.empty()) loadSpatialConfig(o.config, cfg);
    const PointCloud map_cloud = loadPointCloudFile(o.map);
    if (map_cloud.empty()) throw spatial_detail::BadInput{"map '" + o.map + "' has no valid point"};
    const Dataset data = readDataset(o.dataset);
    std::string topic = o.cloud_topic;
    if (topic.empty()) {
      if (data.clouds.size() != 1) {
        std::string names;
        for (const auto& [t, f] : data.clouds) names += (names.empty() ? "" : ", ") + t;
        throw spatial_detail::BadInput{data.clouds.empty()
                                           ? "dataset '" + o.dataset + "' has no cloud stream"
                                           : "dataset has several cloud streams (" + names +
                                                 "): pick one with --cloud-topic"};
      }
      topic = data.clouds.begin()->first;
    }
    const auto it = data.clouds.find(topic);
    if (it == data.clouds.end() || it->second.empty()) {
      throw spatial_detail::BadInput{"cloud topic '" + topic + "' has no frames in dataset '" +
                                     o.dataset + "'"};
    }
    const bool tp = cfg.tracking.objective == SpatialObjective::PointToPlane;
    const bool rp = cfg.recovery.objective == SpatialObjective::PointToPlane;
    using spatial_detail::replay;
    if (tp && rp)
      return replay<SpatialLocalizer<PointToPlane, PointToPlane>>(o, cfg, map_cloud, data, topic);
    if (tp)
      return replay<SpatialLocalizer<PointToPlane, PointToPoint>>(o, cfg, map_cloud, data, topic);
    if (rp)
      return replay<SpatialLocalizer<PointToPoint, PointToPlane>>(o, cfg, map_cloud, data, topic);
    return replay<SpatialLocalizer<PointToPoint, PointToPoint>>(o, cfg, map_cloud, data, topic);
  } catch (const spatial_detail::BadInput& e) {
    std::fprintf(stderr, "%s: %s\n", program.c_str(), e.message.c_str());
  } catch (const Error& e) {
    std::fprintf(stderr, "%s: %s\n", program.c_str(), e.what());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: unexpected error: %s\n", program.c_str(), e.what());
  }
  return 2;
}

}  // namespace drl::examples
