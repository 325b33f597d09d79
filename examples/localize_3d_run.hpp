#pragma once
// The 6 DoF replay of drl_localize: a dataset's depth / 3D cloud stream through the ready-made
// spatial pipeline against a PCD / PLY point map. runSpatial(argc, argv) is the whole program
// (options, replay, outputs, summary), callable from another translation unit so drl_localize
// can dispatch to it for .pcd / .ply maps; drl_localize_3d.cpp is a thin main around it.
//
//   drl_localize_3d --dataset DIR --map MAP.pcd|.ply --initial-pose "x y z roll pitch yaw"
//                   [--cloud-topic NAME] [--base-frame NAME] [--odom-frame NAME]
//                   [--config FILE.yaml] [--trajectory OUT.tum] [--diagnostics OUT.csv] [--quiet]
//   drl_localize_3d --dataset DIR --slam [--initial-pose ...] [--save-map OUT.pcd|.ply|.bt|.ot]
//
// --slam: no map; the first cloud becomes the map at the initial pose (default 0 0 0 0 0 0),
// every accepted cloud is integrated by the map update (default points-outliers, DRL's SLAM;
// drl/pipeline/spatial_slam.hpp).
//
// Frames: each cloud is in its own frame_id; the sensor pose in the base frame comes from the
// dataset's transforms at the cloud's stamp and is applied inside the preprocessing pass (only
// the points that survive the stride are transformed). Odometry: the base pose in the odometry
// frame from the same transforms when the dataset has it, otherwise none (constant-position
// prediction, as for a hand-held camera).
//
// The objectives (point-to-plane or point-to-point, tracking and recovery) are chosen at run
// time (drl/compiled/configured_spatial_localizers.hpp): one Localizer type for the four
// combinations.
//
// Exit codes: 0 success, 2 bad input (message on stderr). Prefix of messages: the program name
// given in argv[0]'s base name.

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <drl/adapters/pcl_cloud_writer.hpp>
#include <drl/adapters/pcl_io.hpp>
#include <drl/adapters/yaml_spatial_config.hpp>
#include <drl/compiled/configured_spatial_localizers.hpp>
#include <drl/mapping/spatial_map_updater.hpp>
#include <drl/replay/dataset.hpp>
#include <drl/replay/tum_trajectory.hpp>
#ifdef DRL_HAVE_OCTOMAP
#include <drl/adapters/octomap_map_file.hpp>
#include <drl/adapters/octomap_occupancy.hpp>
#endif
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "localize_recorder.hpp"
#include "program_options.hpp"
#include "program_report.hpp"
#include "shared/map_smoothing.hpp"

namespace drl::examples {

using SpatialReplayLocalizer = ConfiguredSpatialLocalizer;

namespace spatial_detail {

/// --map / --save-map FILE.bt or FILE.ot: an OctoMap file (drl::octomap).
inline bool isOctoMapPath(const std::string& path) {
  return cli::isSpatialMapPath(path) && !cli::isPointCloudPath(path);
}

struct Options {
  std::string program = "drl_localize_3d";
  std::string dataset, map, config, trajectory, diagnostics, cloud_topic;
  std::string map_update;                // --map-update: overrides map_update.mode
  std::string save_map;                  // --save-map: the updated map, .pcd or .ply
  std::optional<std::string> map_cache;  // --map-cache: overrides map.cache
  /// When the program started: the summary's start-up is from here to the first update's pose.
  std::chrono::steady_clock::time_point started = std::chrono::steady_clock::now();
  std::string base_frame = "camera_link";
  std::string odom_frame = "odom";
  std::optional<Pose3> initial;
  bool slam = false;  // --slam: no map; the first cloud starts one (startSpatialSlam)
  bool quiet = false;
};

inline void addOptions(CLI::App& app, Options& o) {
  app.add_option("--dataset", o.dataset,
                 "dataset with a cloud stream (drl_simulate_depth, rosbag_to_dataset)")
      ->required()
      ->type_name("DIR");
  auto* map =
      app.add_option("--map", o.map,
                     "point map, .pcd or .ply (normals used when present), or an OctoMap "
                     "file, .bt or .ot (the centres of its occupied voxels)")
          ->type_name("FILE")
          ->check(CLI::Validator(
              [](std::string& s) -> std::string {
                return cli::isSpatialMapPath(s)
                           ? ""
                           : "must be a .pcd or .ply point map or a .bt or .ot OctoMap, got '" + s +
                                 "'";
              },
              ""));
  app.add_flag("--slam", o.slam,
               "no map: start one from the first cloud at --initial-pose (default 0 0 0 0 0 0) "
               "and build it with the map update (default points-outliers, DRL's SLAM)")
      ->excludes(map);
  cli::addPose(app, "--initial-pose", o.initial,
               "base pose in the map at the first cloud (m, rad); required with --map: 6 DoF "
               "global localization without a prior is not available yet");
  app.add_option("--cloud-topic", o.cloud_topic, "cloud stream to replay (default: the only one)")
      ->type_name("NAME");
  app.add_option("--base-frame", o.base_frame, "robot / camera base frame")->capture_default_str();
  app.add_option("--odom-frame", o.odom_frame, "odometry frame, used when the dataset has it")
      ->capture_default_str();
  cli::addInputFile(app, "--config", o.config, "FILE.yaml",
                    "parameters (examples/config/spatial_default.yaml); unknown keys are errors");
  cli::addOutputFile(app, "--trajectory", o.trajectory, "OUT.tum",
                     "accepted poses of the base in the map");
  cli::addOutputFile(app, "--diagnostics", o.diagnostics, "OUT.csv",
                     "one row per update: status, metrics, stage times");
  cli::addMapUpdateMode(app, o.map_update, "cloud", "log-odds voxels with free-space clearing");
  cli::addMapCache(app, o.map_cache);
  cli::addOutputFile(app, "--save-map", o.save_map, "OUT.pcd|OUT.ply|OUT.bt|OUT.ot",
                     "the updated map at the end (needs a map update): its points as PCD / "
                     "PLY, or, with --map-update occupancy, its voxels as an OctoMap file");
  app.add_flag("--quiet", o.quiet, "no progress line");
  cli::addDimension(app, {3},
                    "3: the 6 DoF program (drl_localize --dimension 3 --slam picks it without a "
                    "map)");
}

inline int replay(const Options& o, const SpatialPipelineConfig& cfg, const PointCloud& map_cloud,
                  const Dataset& data, const std::string& topic) {
  using Clock = std::chrono::steady_clock;
  const auto ms = [](Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double, std::milli>(b - a).count();
  };
  const std::vector<CloudFrame>& frames = data.clouds.at(topic);
  TransformBuffer tf;
  data.fillTransformBuffer(tf);
  const auto same = [](const std::string& a, const std::string& b) {
    return TransformBuffer::normalize(a) == TransformBuffer::normalize(b);
  };
  if (!same(frames.front().frame_id, o.base_frame) && !tf.hasFrame(o.base_frame)) {
    throw cli::BadInput("base frame '" + o.base_frame +
                        "' is not in the dataset's transforms (clouds are in '" +
                        frames.front().frame_id + "'; see --base-frame)");
  }
  const bool have_odom = tf.hasFrame(o.odom_frame);

  const auto t_map = Clock::now();
  // map.mls_radius: the map's points smoothed first (the time counts as building the map).
  PointCloud smoothed;
  if (cfg.map.mls_radius > 0.0) {
    smoothed = smoothMap(map_cloud, cfg.map);
    if (smoothed.empty())
      throw cli::BadInput("map '" + o.map + "': MLS smoothing left no point (map.mls_radius " +
                          std::to_string(cfg.map.mls_radius) +
                          " m holds fewer than 3 neighbours of any point)");
  }
  MapCacheReport cache;
  StampedCloud cloud;
  const auto sensorPose = [&](const StampedCloud& c) {
    return same(c.frame_id, o.base_frame) ? Pose3::Identity()
                                          : tf.lookup(o.base_frame, c.frame_id, c.stamp);
  };
  // --slam: the first cloud with a sensor pose becomes the map, at the initial pose.
  std::size_t seed_frame = 0;
  const auto makeLocalizer = [&]() -> SpatialReplayLocalizer {
    if (!o.slam)
      return makeConfiguredSpatialLocalizer(cfg.map.mls_radius > 0.0 ? smoothed : map_cloud, cfg,
                                            &cache);
    for (; seed_frame < frames.size(); ++seed_frame) {
      data.loadCloud(topic, seed_frame, cloud);
      Pose3 sensor;
      try {
        sensor = sensorPose(cloud);
      } catch (const TransformError&) {
        continue;  // outside the recording's transforms: the next cloud starts the map
      }
      return startConfiguredSpatialSlam(cloud.cloud, sensor, o.initial.value_or(Pose3::Identity()),
                                        cloud.stamp, cfg);
    }
    throw cli::BadInput("--slam: no cloud of '" + topic + "' has a sensor pose to start from");
  };
  SpatialReplayLocalizer localizer = makeLocalizer();
  const std::size_t seed_points = localizer.map().points.size();
  const double map_ms = ms(t_map, Clock::now());
  warnAboutMapCache(o.program, cache);
  if (!o.slam) localizer.setPose(*o.initial, frames.front().stamp);

  ReplayRecorder rec({o.program, "clouds", "cloud file read", "update", "cloud -> validated pose",
                      Diagnostics::Spatial},
                     frames.size(), o.quiet, o.trajectory, o.diagnostics);
  std::optional<double> startup_ms;  // program start to the end of the first update
  // --slam: clouds before the seed had no sensor pose; the seed's own update confirms the start.
  for (std::size_t k = seed_frame; k < frames.size(); ++k) {
    const auto t0 = Clock::now();
    data.loadCloud(topic, k, cloud);
    const auto t1 = Clock::now();
    Pose3 odom = Pose3::Identity();
    try {
      localizer.preprocess.setSensorPose(sensorPose(cloud));
      if (have_odom) odom = tf.lookup(o.odom_frame, o.base_frame, cloud.stamp);
    } catch (const TransformError& e) {
      rec.skip(k, e.what());  // clouds at the very ends of a recording may lie outside the tf range
      continue;
    }
    const UpdateReport r = localizer.update(cloud.cloud, odom, cloud.stamp);
    if (!startup_ms) startup_ms = ms(o.started, Clock::now());
    rec.update(k, cloud.stamp, r, ms(t0, t1), ms(t1, Clock::now()));
  }
  rec.finish();
  if (isOctoMapPath(o.save_map)) {
#ifdef DRL_HAVE_OCTOMAP
    // Voxels are in the map's local frame; maps with an origin (double precision) would need
    // the origin added to every key, which OctoMap's 16-bit keys cannot hold in general.
    if (localizer.mapOrigin() != Eigen::Vector3d::Zero())
      throw Error("--save-map " + o.save_map + ": OctoMap files of maps with an origin (" +
                  "double-precision coordinates) are not supported; save .pcd or .ply");
    saveOctoMap(localizer.map_updater.occupancy()->store(), cfg.map_update.occupancy, o.save_map);
#endif
  } else if (!o.save_map.empty()) {
    // The map's points are kept relative to its origin (double-precision maps): back to the
    // frame of the map file.
    const auto& map = localizer.map();
    PointCloud out;
    out.points.reserve(map.points.size());
    for (const Eigen::Vector3f& p : map.points)
      out.points.push_back((p.cast<double>() + localizer.mapOrigin()).cast<float>());
    if (map.hasNormals()) out.normals = map.normals;
    savePointCloudFile(out, o.save_map);
  }
  rec.printCounts(map_ms, cache, startup_ms);
  if (o.slam)
    std::printf("  slam: started from cloud %zu with %zu map points\n", seed_frame, seed_points);
  if (cfg.map.mls_radius > 0.0)
    std::printf("  map smoothed by MLS (radius %g m, order %d): %zu -> %zu points\n",
                cfg.map.mls_radius, cfg.map.mls_polynomial_order, map_cloud.size(),
                smoothed.size());
  if (cfg.map_update.mode != MapUpdateMode::None) {
    std::printf("  map update (%s): %llu points added, %llu removed; the map has %zu points%s%s\n",
                mapUpdateModeName(cfg.map_update.mode),
                static_cast<unsigned long long>(localizer.map_updater.pointsAdded()),
                static_cast<unsigned long long>(localizer.map_updater.pointsRemoved()),
                localizer.map().points.size(), o.save_map.empty() ? "" : ", saved to ",
                o.save_map.c_str());
  }
  rec.printTimes();
  return 0;
}

/// The cloud stream to replay: --cloud-topic, or the dataset's only one.
inline std::string cloudTopic(const Options& o, const Dataset& data) {
  std::string topic = o.cloud_topic;
  if (topic.empty()) {
    if (data.clouds.size() != 1) {
      std::string names;
      for (const auto& [t, f] : data.clouds) names += (names.empty() ? "" : ", ") + t;
      throw cli::BadInput(data.clouds.empty() ? "dataset '" + o.dataset + "' has no cloud stream"
                                              : "dataset has several cloud streams (" + names +
                                                    "): pick one with --cloud-topic");
    }
    topic = data.clouds.begin()->first;
  }
  const auto it = data.clouds.find(topic);
  if (it == data.clouds.end() || it->second.empty()) {
    throw cli::BadInput("cloud topic '" + topic + "' has no frames in dataset '" + o.dataset + "'");
  }
  return topic;
}

}  // namespace spatial_detail

/// The whole drl_localize_3d program; returns the exit code (0, or 2 on bad input).
inline int runSpatial(int argc, char** argv) {
  spatial_detail::Options o;
  o.program = cli::programName(argc, argv, o.program);
  CLI::App app{
      "Replays a dataset's cloud stream through the 6 DoF localization pipeline "
      "against a point map; writes the trajectory (TUM) and per-update diagnostics (CSV).",
      o.program};
  spatial_detail::addOptions(app, o);
  app.footer("Exit codes: 0 success, 2 bad input (message on stderr).");
  if (const auto code = cli::parse(app, argc, argv)) return *code;
  try {
    SpatialPipelineConfig cfg;
    if (!o.config.empty()) loadSpatialConfig(o.config, cfg);
    if (o.map_cache) cfg.map.cache = *o.map_cache;
    // --slam starts from an empty map: nothing to cache.
    cfg.map.cache = o.slam ? std::string() : mapCachePath(cfg.map.cache, o.map);
    if (!o.map_update.empty())
      cfg.map_update.mode = *enumFromName<MapUpdateMode>(o.map_update, kMapUpdateModeNames);
    // --slam builds the map with DRL's SLAM integration unless a map update is chosen.
    if (o.slam && cfg.map_update.mode == MapUpdateMode::None)
      cfg.map_update.mode = MapUpdateMode::PointsOutliers;
    if (!o.save_map.empty() && cfg.map_update.mode == MapUpdateMode::None)
      throw cli::BadInput("--save-map needs a map update (--map-update or map_update.mode)");
    if (!o.slam && o.map.empty()) throw cli::BadInput("--map is required (or --slam)");
    // MLS smooths a map file's points once; a SLAM map grows from the clouds instead.
    if (o.slam && cfg.map.mls_radius > 0.0)
      throw cli::BadInput(
          "--slam builds its map from the clouds: map.mls_radius smooths a map "
          "file (set it to 0)");
    if (!o.slam && !o.initial)
      throw cli::BadInput(
          "--initial-pose is required with --map: 6 DoF global localization "
          "without a prior is not available yet");
    if (!o.save_map.empty()) {
      if (spatial_detail::isOctoMapPath(o.save_map)) {
#ifndef DRL_HAVE_OCTOMAP
        throw cli::BadInput("--save-map '" + o.save_map +
                            "': this build has no OctoMap (drl::octomap); save .pcd or .ply");
#endif
        if (cfg.map_update.mode != MapUpdateMode::Occupancy)
          throw cli::BadInput("--save-map '" + o.save_map +
                              "': an OctoMap file needs --map-update occupancy");
      } else if (!cli::isPointCloudPath(o.save_map)) {
        throw cli::BadInput("--save-map '" + o.save_map + "': must end in .pcd, .ply, .bt or .ot");
      }
      cli::requireOutputDirectory(o.save_map);
    }
    PointCloud map_cloud;
    if (o.slam) {
      // no map: the first cloud starts one (spatial_detail::replay)
    } else if (spatial_detail::isOctoMapPath(o.map)) {
#ifdef DRL_HAVE_OCTOMAP
      // A .ot file holds log-odds, classified with the parameters' occupancy threshold.
      map_cloud = loadOctoMapFile(o.map, cfg.map_update.occupancy.occupied_threshold).occupied;
#else
      throw cli::BadInput("--map '" + o.map +
                          "': this build has no OctoMap (drl::octomap); use a .pcd or .ply map");
#endif
    } else {
      map_cloud = loadPointCloudFile(o.map);
    }
    if (!o.slam && map_cloud.empty()) throw cli::BadInput("map '" + o.map + "' has no valid point");
    const Dataset data = readDataset(o.dataset);
    return spatial_detail::replay(o, cfg, map_cloud, data, spatial_detail::cloudTopic(o, data));
  } catch (const Error& e) {
    return cli::reportBadInput(o.program, e.what());
  } catch (const std::exception& e) {
    return cli::reportBadInput(o.program, std::string("unexpected error: ") + e.what());
  }
}

}  // namespace drl::examples
