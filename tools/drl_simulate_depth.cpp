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

namespace {

constexpr const char* kUsage = R"(usage: drl_simulate_depth OUTDIR [options]

Writes a simulated depth-camera dataset into OUTDIR: the cloud stream /camera/depth/points
(frame camera_depth_optical_frame: z forward, x right, y down), /tf_static camera_link ->
camera_depth_optical_frame, exact ground truth map -> camera_link at every frame, and
OUTDIR/simulation.txt with the parameters and the initial pose.

Map (default: --synthetic-map):
  --map FILE               a .ply or .pcd point map, with normals or without (then estimated)
  --synthetic-map          the built-in 4 x 5 m floor with boxes
  --surfel-scale S         surfel radius = S x mean 4-neighbour spacing (default 1.0)
Motion:
  --motion free-fly|translation|rotation   (default free-fly)
  --frames N               number of frames (default 300)
  --rate HZ                frame rate (default 30)
  --speed V                mean speed, m/s (default 0.3; free-fly and translation)
  --angular-speed-max W    peak angular speed, deg/s (default 30)
  --start-time T0          stamp of the first frame (default 100)
  --clearance C            height kept above the highest map point, m (default 0.9)
Camera (Kinect defaults):
  --resolution WxH         image size (default 640x480); the field of view stays
  --fov "H V"              field of view, deg (default "57 43")
  --range "MIN MAX"        valid depths, m (default "0.8 4")
  --noise K                depth noise sigma = K z^2, 1/m (default 0.0019)
Odometry (none by default: a handheld camera has none):
  --odometry               also write odom -> camera_link on /tf and /odom, with noise
  --odom-noise S           its relative noise (default 0.02)
Output:
  --png-every N            write OUTDIR/preview/frame_<k>.png for every N-th frame
  --seed N                 random seed (default 1); equal seeds give identical datasets
  --help
Exit status: 0 on success, 2 on bad options or an unreadable map, 1 on a write error.
)";

struct UsageError : drl::Error {
  using drl::Error::Error;
};

double parseNumber(const std::string& option, const std::string& text) {
  double v = 0.0;
  const char* b = text.data();
  const char* e = b + text.size();
  const auto r = std::from_chars(b, e, v);
  if (r.ec != std::errc() || r.ptr != e || !std::isfinite(v)) {
    throw UsageError(option + ": expected a number, got '" + text + "'");
  }
  return v;
}

std::vector<double> parseNumbers(const std::string& option, std::string text, std::size_t count,
                                 char extra_separator = ',') {
  for (char& c : text) {
    if (c == ',' || c == extra_separator) c = ' ';
  }
  std::istringstream ss(text);
  std::vector<double> out;
  for (std::string tok; ss >> tok;) out.push_back(parseNumber(option, tok));
  if (out.size() != count) {
    throw UsageError(option + ": expected " + std::to_string(count) + " numbers, got '" + text +
                     "'");
  }
  return out;
}

std::uint64_t parseCount(const std::string& option, const std::string& s) {
  std::uint64_t v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size()) {
    throw UsageError(option + ": expected a non-negative integer, got '" + s + "'");
  }
  return v;
}

std::string quoteArg(const std::string& a) {
  return a.find_first_of(" \t;\"'") == std::string::npos ? a : "\"" + a + "\"";
}

struct Options {
  std::string outdir;
  std::optional<std::string> map;
  bool synthetic = false;
  float surfel_scale = 1.0f;
  drl::sim::CameraTrajectoryOptions trajectory;
  std::size_t frames = 300;
  double rate = 30.0;
  double start_time = 100.0;
  drl::sim::DepthCameraModel camera = drl::sim::DepthCameraModel::kinect();
  bool odometry = false;
  double odom_noise = 0.02;
  std::size_t png_every = 0;
  std::uint64_t seed = 1;
};

Options parseOptions(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw UsageError(a + " needs a value");
      return argv[++i];
    };
    auto positive = [&](double v) {
      if (!(v > 0.0)) throw UsageError(a + " must be > 0");
      return v;
    };
    if (a == "--map") {
      o.map = value();
    } else if (a == "--synthetic-map") {
      o.synthetic = true;
    } else if (a == "--surfel-scale") {
      o.surfel_scale = static_cast<float>(positive(parseNumber(a, value())));
    } else if (a == "--motion") {
      try {
        o.trajectory.motion = drl::sim::parseCameraMotion(value());
      } catch (const drl::Error& e) {
        throw UsageError(std::string("--motion: ") + e.what());
      }
    } else if (a == "--frames") {
      o.frames = parseCount(a, value());
      if (o.frames == 0) throw UsageError("--frames must be >= 1");
    } else if (a == "--rate") {
      o.rate = positive(parseNumber(a, value()));
    } else if (a == "--speed") {
      o.trajectory.speed = positive(parseNumber(a, value()));
    } else if (a == "--angular-speed-max") {
      o.trajectory.max_angular_speed = drl::radians(positive(parseNumber(a, value())));
    } else if (a == "--start-time") {
      o.start_time = parseNumber(a, value());
      if (o.start_time < 0.0) throw UsageError("--start-time must be >= 0");
    } else if (a == "--clearance") {
      o.trajectory.clearance = parseNumber(a, value());
      if (o.trajectory.clearance < 0.0) throw UsageError("--clearance must be >= 0");
    } else if (a == "--resolution") {
      const auto v = parseNumbers(a, value(), 2, 'x');
      if (v[0] < 1 || v[1] < 1 || v[0] != std::floor(v[0]) || v[1] != std::floor(v[1])) {
        throw UsageError("--resolution: expected WxH in whole pixels");
      }
      o.camera.width = static_cast<int>(v[0]);
      o.camera.height = static_cast<int>(v[1]);
    } else if (a == "--fov") {
      const auto v = parseNumbers(a, value(), 2);
      o.camera.hfov = drl::radians(v[0]);
      o.camera.vfov = drl::radians(v[1]);
    } else if (a == "--range") {
      const auto v = parseNumbers(a, value(), 2);
      o.camera.min_range = static_cast<float>(v[0]);
      o.camera.max_range = static_cast<float>(v[1]);
    } else if (a == "--noise") {
      o.camera.noise_k = static_cast<float>(parseNumber(a, value()));
    } else if (a == "--odometry") {
      o.odometry = true;
    } else if (a == "--odom-noise") {
      o.odom_noise = parseNumber(a, value());
      if (o.odom_noise < 0.0) throw UsageError("--odom-noise must be >= 0");
    } else if (a == "--png-every") {
      o.png_every = parseCount(a, value());
    } else if (a == "--seed") {
      o.seed = parseCount(a, value());
    } else if (!a.empty() && a[0] == '-') {
      throw UsageError("unknown option '" + a + "' (see --help)");
    } else if (o.outdir.empty()) {
      o.outdir = a;
    } else {
      throw UsageError("unexpected argument '" + a + "' (OUTDIR is already '" + o.outdir + "')");
    }
  }
  if (o.outdir.empty()) throw UsageError("missing OUTDIR (see --help)");
  if (o.map && o.synthetic) throw UsageError("give either --map or --synthetic-map, not both");
  if (!o.map) o.synthetic = true;
  try {
    o.camera.validate();
  } catch (const drl::Error& e) {
    throw UsageError(e.what());
  }
  o.trajectory.duration = static_cast<double>(o.frames) / o.rate;
  o.trajectory.seed = o.seed;
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (std::string(argv[i]) == "--help" || std::string(argv[i]) == "-h") {
      std::cout << kUsage;
      return 0;
    }
  }
  const auto wall_start = std::chrono::steady_clock::now();
  Options opt;
  drl::sim::SurfelMap map;
  std::string map_name;
  try {
    opt = parseOptions(argc, argv);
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
    std::cerr << "drl_simulate_depth: " << e.what() << "\n";
    return 2;
  }
  const double load_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();

  const drl::sim::CameraTrajectory trajectory(opt.trajectory, map.min.cast<double>(),
                                              map.max.cast<double>());
  drl::sim::DepthSimulationConfig config;
  config.start_time = opt.start_time;
  config.rate = opt.rate;
  config.frames = opt.frames;
  config.camera = opt.camera;
  config.seed = opt.seed;
  config.odometry = opt.odometry;
  config.odometry_noise.sigma = opt.odom_noise;
  config.source = "drl_simulate_depth";
  for (int i = 1; i < argc; ++i) config.source += " " + quoteArg(argv[i]);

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
      drl::sim::writeDepthPng((preview / name).string(), opt.camera.width, opt.camera.height,
                              camera.measuredDepth(), opt.camera.min_range, opt.camera.max_range);
    };
    drl::sim::simulateDepthDataset(
        map, [&](double t) { return trajectory.pose(t); }, config, opt.outdir, &stats, on_frame);

    const drl::Pose3 start = trajectory.pose(0.0);
    // ZYX as drl::makePose3 composes them (Eigen's eulerAngles() folds angles differently).
    const Eigen::Matrix3d& r = start.linear();
    const double yaw = std::atan2(r(1, 0), r(0, 0));
    const double pitch = std::asin(std::clamp(-r(2, 0), -1.0, 1.0));
    const double roll = std::atan2(r(2, 1), r(2, 2));
    double mean_speed = 0.0, peak_rate = 0.0;
    trajectory.measure(mean_speed, peak_rate);
    const std::string info_path = (std::filesystem::path(opt.outdir) / "simulation.txt").string();
    std::ofstream info(info_path);
    info.precision(10);
    info << "# drl_simulate_depth parameters, one 'key value...' per line\n"
         << "# initial_pose: camera_link in the map frame, x y z roll pitch yaw (rad, ZYX)\n"
         << "initial_pose " << start.translation().x() << " " << start.translation().y() << " "
         << start.translation().z() << " " << roll << " " << pitch << " " << yaw << "\n"
         << "map " << map_name << "\n"
         << "motion " << drl::sim::cameraMotionName(opt.trajectory.motion) << "\n"
         << "frames " << opt.frames << "\n"
         << "rate " << opt.rate << "\n"
         << "start_time " << opt.start_time << "\n"
         << "seed " << opt.seed << "\n"
         << "clearance " << opt.trajectory.clearance << "\n"
         << "mean_speed " << mean_speed << "\n"
         << "peak_angular_speed " << peak_rate << "\n"
         << "resolution " << opt.camera.width << " " << opt.camera.height << "\n"
         << "fov " << drl::degrees(opt.camera.hfov) << " " << drl::degrees(opt.camera.vfov) << "\n"
         << "range " << opt.camera.min_range << " " << opt.camera.max_range << "\n"
         << "noise_k " << opt.camera.noise_k << "\n"
         << "surfel_scale " << opt.surfel_scale << "\n"
         << "odometry " << (opt.odometry ? 1 : 0) << "\n";
    if (opt.odometry) info << "odom_noise " << opt.odom_noise << "\n";
    info << "points_per_frame " << stats.min_points << " " << stats.mean_points << " "
         << stats.max_points << "  (min mean max)\n";
    info.close();
    if (!info) throw drl::Error("error writing " + info_path);
  } catch (const std::exception& e) {
    std::cerr << "drl_simulate_depth: " << e.what() << "\n";
    return 1;
  }
  const double total =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  double mean_speed = 0.0, peak_rate = 0.0;
  trajectory.measure(mean_speed, peak_rate);
  std::cout << "drl_simulate_depth: " << opt.frames << " frames of "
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
