// drl_simulate_depth: writes a simulated depth-camera dataset (cloud stream, tf, ground truth)
// from a point map with normals: a Kinect-like camera moving over the map, its frames rendered
// from the map's surfels with occlusion and depth noise. See docs/simulation_depth.md.

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>

#include "drl/adapters/pcl_io.hpp"
#include "drl/core/error.hpp"
#include "drl/core/pose.hpp"
#include "drl/replay/dataset.hpp"
#include "drl/sim/camera_trajectory.hpp"
#include "drl/sim/depth_camera.hpp"
#include "drl/sim/depth_dataset_simulator.hpp"
#include "drl/sim/depth_image.hpp"
#include "drl/sim/surfel_map.hpp"
#include "drl/sim/synthetic_scene.hpp"
#include "program_options.hpp"
#include "program_report.hpp"

namespace {

constexpr const char* kProgram = "drl_simulate_depth";

drl::sim::DepthSimulationConfig defaultSimulation() {
  drl::sim::DepthSimulationConfig c;
  c.odometry_noise.sigma = 0.02;
  return c;
}

struct Options {
  std::string outdir;
  std::optional<std::string> map;
  bool synthetic = false;
  float surfel_scale = 1.0f;
  drl::sim::CameraTrajectoryOptions trajectory;
  drl::sim::DepthSimulationConfig sim = defaultSimulation();  // options write into it
  std::size_t png_every = 0;
};

void addOptions(CLI::App& app, Options& o) {
  using drl::cli::nonNegative;
  using drl::cli::positive;
  drl::sim::DepthCameraModel& camera = o.sim.camera;
  app.option_defaults()->always_capture_default();
  app.add_option("OUTDIR", o.outdir, "folder the dataset is written to")->required();

  app.option_defaults()->group("Map (default: --synthetic-map)");
  auto* map = app.add_option_function<std::string>(
                     "--map", [&o](const std::string& s) { o.map = s; },
                     "a .ply or .pcd point map, with normals or without (then estimated)")
                  ->type_name("FILE");
  app.add_flag("--synthetic-map", o.synthetic, "the built-in 4 x 5 m floor with boxes")
      ->excludes(map);
  app.add_option("--surfel-scale", o.surfel_scale, "surfel radius = S x mean 4-neighbour spacing")
      ->check(positive());

  app.option_defaults()->group("Motion");
  drl::cli::addParsed(app, "--motion", o.trajectory.motion, drl::sim::parseCameraMotion,
                      "free-fly, translation or rotation (default free-fly)");
  app.add_option("--frames", o.sim.frames, "number of frames")->check(positive());
  app.add_option("--rate", o.sim.rate, "frame rate, Hz")->check(positive());
  app.add_option("--speed", o.trajectory.speed, "mean speed, m/s (free-fly and translation)")
      ->check(positive());
  app.add_option_function<double>(
         "--angular-speed-max",
         [&o](double w) { o.trajectory.max_angular_speed = drl::radians(w); },
         "peak angular speed, deg/s (default 30)")
      ->check(positive());
  app.add_option("--start-time", o.sim.start_time, "stamp of the first frame")
      ->check(nonNegative());
  app.add_option("--clearance", o.trajectory.clearance,
                 "height kept above the highest map point, m")
      ->check(nonNegative());

  app.option_defaults()->group("Camera (Kinect defaults)");
  drl::cli::addNumbers(
      app, "--resolution", 2,
      [&camera](const std::vector<double>& v) {
        if (v[0] < 1 || v[1] < 1 || v[0] != std::floor(v[0]) || v[1] != std::floor(v[1])) {
          throw CLI::ValidationError("--resolution", "expected WxH in whole pixels");
        }
        camera.width = static_cast<int>(v[0]);
        camera.height = static_cast<int>(v[1]);
      },
      "image size (default 640x480); the field of view stays", 'x')
      ->type_name("WxH");
  drl::cli::addNumbers(
      app, "--fov", 2,
      [&camera](const std::vector<double>& v) {
        camera.hfov = drl::radians(v[0]);
        camera.vfov = drl::radians(v[1]);
      },
      "field of view, deg (default \"57 43\")")
      ->type_name("\"H V\"");
  drl::cli::addNumbers(
      app, "--range", 2,
      [&camera](const std::vector<double>& v) {
        camera.min_range = static_cast<float>(v[0]);
        camera.max_range = static_cast<float>(v[1]);
      },
      "valid depths, m (default \"0.8 4\")")
      ->type_name("\"MIN MAX\"");
  app.add_option("--noise", camera.noise_k, "depth noise sigma = K z^2, 1/m")
      ->check(drl::cli::finite());

  app.option_defaults()->group("Odometry (none by default: a handheld camera has none)");
  app.add_flag("--odometry", o.sim.odometry,
               "also write odom -> camera_link on /tf and /odom, with noise");
  app.add_option("--odom-noise", o.sim.odometry_noise.sigma, "its relative noise")
      ->check(nonNegative());

  app.option_defaults()->group("Output");
  app.add_option("--png-every", o.png_every,
                 "write OUTDIR/preview/frame_<k>.png for every N-th frame");
  app.add_option("--seed", o.sim.seed, "random seed; equal seeds give identical datasets");
}

/// What CLI11 cannot check: the camera model as a whole; then the derived settings.
void checkOptions(Options& o) {
  if (!o.map) o.synthetic = true;
  o.sim.camera.validate();  // throws drl::Error
  o.trajectory.duration = static_cast<double>(o.sim.frames) / o.sim.rate;
  o.trajectory.seed = o.sim.seed;
}

}  // namespace

static int run(int argc, char** argv) {
  Options opt;
  CLI::App app{
      "Writes a simulated depth-camera dataset into OUTDIR: the cloud stream "
      "/camera/depth/points (frame camera_depth_optical_frame: z forward, x right, y down), "
      "/tf_static camera_link -> camera_depth_optical_frame, exact ground truth map -> "
      "camera_link at every frame, and OUTDIR/simulation.txt with the parameters and the "
      "initial pose.",
      kProgram};
  addOptions(app, opt);
  app.footer(
      "Exit status: 0 on success, 2 on bad options or an unreadable map, 1 on a write error.");
  if (const auto code = drl::cli::parse(app, argc, argv)) return *code;
  const auto wall_start = std::chrono::steady_clock::now();
  drl::sim::SurfelMap map;
  std::string map_name;
  try {
    checkOptions(opt);
    drl::PointCloud cloud;
    if (opt.synthetic) {
      cloud = drl::sim::makeSyntheticScene();
      map_name = "synthetic";
    } else {
      map_name = std::filesystem::absolute(*opt.map).lexically_normal().string();
      cloud = drl::loadPointCloudFile(map_name);
    }
    drl::sim::SurfelOptions surfels;
    surfels.radius_scale = opt.surfel_scale;
    map = drl::sim::SurfelMap::fromCloud(cloud, surfels);
  } catch (const std::exception& e) {
    return drl::cli::reportBadInput(kProgram, e.what());
  }
  const double load_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();

  const drl::sim::CameraTrajectory trajectory(opt.trajectory, map.min.cast<double>(),
                                              map.max.cast<double>());
  drl::sim::DepthSimulationConfig& config = opt.sim;
  config.source = drl::cli::commandLine(kProgram, argc, argv);

  drl::sim::DepthSimulationStats stats;
  try {
    std::filesystem::create_directories(opt.outdir);
    const std::filesystem::path preview = std::filesystem::path(opt.outdir) / "preview";
    if (opt.png_every > 0) std::filesystem::create_directories(preview);
    const auto on_frame = [&](std::size_t k, const drl::sim::DepthCamera& camera,
                              const drl::PointCloud&) {
      if (opt.png_every == 0 || k % opt.png_every != 0) return;
      char name[32];
      std::snprintf(name, sizeof(name), "frame_%06zu.png", k);
      drl::sim::writeDepthPng((preview / name).string(), opt.sim.camera.width,
                              opt.sim.camera.height, camera.measuredDepth(),
                              opt.sim.camera.min_range, opt.sim.camera.max_range);
    };
    drl::sim::simulateDepthDataset(
        map, [&](double t) { return trajectory.pose(t); }, config, opt.outdir, &stats, on_frame);

    const drl::Pose3 start = trajectory.pose(0.0);
    const Eigen::Vector3d rpy = drl::cli::rollPitchYaw(start.linear());
    double mean_speed = 0.0, peak_rate = 0.0;
    trajectory.measure(mean_speed, peak_rate);
    const std::string info_path = (std::filesystem::path(opt.outdir) / "simulation.txt").string();
    drl::cli::writeParameterFile(info_path, kProgram, [&](std::ostream& info) {
      const drl::sim::DepthCameraModel& c = opt.sim.camera;
      info << "# initial_pose: camera_link in the map frame, x y z roll pitch yaw (rad, ZYX)\n"
           << "initial_pose " << start.translation().x() << " " << start.translation().y() << " "
           << start.translation().z() << " " << rpy.x() << " " << rpy.y() << " " << rpy.z() << "\n"
           << "map " << map_name << "\n"
           << "motion " << drl::sim::cameraMotionName(opt.trajectory.motion) << "\n"
           << "frames " << opt.sim.frames << "\n"
           << "rate " << opt.sim.rate << "\n"
           << "start_time " << opt.sim.start_time << "\n"
           << "seed " << opt.sim.seed << "\n"
           << "clearance " << opt.trajectory.clearance << "\n"
           << "mean_speed " << mean_speed << "\n"
           << "peak_angular_speed " << peak_rate << "\n"
           << "resolution " << c.width << " " << c.height << "\n"
           << "fov " << drl::degrees(c.hfov) << " " << drl::degrees(c.vfov) << "\n"
           << "range " << c.min_range << " " << c.max_range << "\n"
           << "noise_k " << c.noise_k << "\n"
           << "surfel_scale " << opt.surfel_scale << "\n"
           << "odometry " << (opt.sim.odometry ? 1 : 0) << "\n";
      if (opt.sim.odometry) info << "odom_noise " << opt.sim.odometry_noise.sigma << "\n";
      info << "points_per_frame " << stats.min_points << " " << stats.mean_points << " "
           << stats.max_points << "  (min mean max)\n";
    });
  } catch (const std::exception& e) {
    std::cerr << "drl_simulate_depth: " << e.what() << "\n";
    return 1;
  }
  const double total =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  double mean_speed = 0.0, peak_rate = 0.0;
  trajectory.measure(mean_speed, peak_rate);
  std::cout << "drl_simulate_depth: " << opt.sim.frames << " frames of "
            << drl::sim::cameraMotionName(opt.trajectory.motion) << " over " << map_name << " ("
            << map.size() << " surfels, median radius " << map.medianRadius() * 1000.0f
            << " mm)\n  mean speed " << mean_speed << " m/s, peak angular speed "
            << drl::degrees(peak_rate) << " deg/s\n  points per frame: min " << stats.min_points
            << ", mean " << static_cast<long>(stats.mean_points) << ", max " << stats.max_points
            << "\n  rendering " << 1000.0 * stats.render_seconds / stats.frames
            << " ms/frame, writing " << 1000.0 * stats.write_seconds / stats.frames
            << " ms/frame, map " << load_seconds << " s\n  wrote " << opt.outdir << " in " << total
            << " s\n";
  return 0;
}

// The summary on standard output is part of the result: a failed write (a full disk, a closed
// pipe) is an error, never exit 0 with the output lost.
int main(int argc, char** argv) {
  return drl::cli::finishStdout("drl_simulate_depth", run(argc, argv));
}
