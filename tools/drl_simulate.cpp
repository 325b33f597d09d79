// drl_simulate: writes a simulated dataset (the format of rosbag_to_dataset) from a map: a
// robot driving a path, noisy wheel odometry, 2D lasers ray-cast into the map with every beam
// at its own time, and exact ground truth. See docs/simulation.md.

#include <charconv>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "drl/core/error.hpp"
#include "drl/core/pose.hpp"
#include "drl/replay/dataset.hpp"
#include "drl/adapters/yaml_occupancy_grid.hpp"
#include "drl/sim/dataset_simulator.hpp"
#include "drl/sim/free_space.hpp"
#include "drl/sim/synthetic_map.hpp"
#include "drl/sim/trajectory_generator.hpp"

namespace {

constexpr const char* kUsage = R"(usage: drl_simulate OUTDIR [options]

Writes a simulated drl dataset into OUTDIR: /tf (odom -> base_footprint at the odometry rate,
static base_footprint -> laser), /odom, /scan (and /scan_back), exact ground truth in the map
frame, and OUTDIR/simulation.txt with the parameters used.

Map (default: --synthetic-map):
  --map FILE.yaml          a ROS map_server map
  --synthetic-map          the built-in 12 x 8 m room; also writes OUTDIR/map.yaml + map.pgm
  --map-resolution M       cell size of the synthetic map (default 0.05)
Path (must stay in free space):
  --path circle|figure8|waypoints   (default circle)
  --radius R               circle radius; figure8: lobes 4R x 2R in all; waypoints: loop of
                           5 x 3.5 m scaled by R/2 (defaults 2, 1.5, 2)
  --center "X Y"           centre of the path in the map frame
  --initial-pose "X Y YAW" start pose of base_footprint instead (circle: turning left)
  --waypoints "X Y; X Y; ..."  explicit waypoints (map frame), implies --path waypoints
  --turn-radius R          waypoint corner radius (default 0.5)
  --no-loop                waypoints: stop at the last waypoint instead of looping
  Without --center/--initial-pose: the synthetic room's centre (6, 4); for --map files, the
  largest free area is searched (0.3 m clearance, radius 2 down to 0.5 m unless --radius).
Motion:
  --speed V                cruise speed, m/s (default 0.5)
  --angular-speed-max W    rad/s (default 0.8); the robot slows down in tighter turns
  --acceleration A         m/s^2 (default 0.5); the robot starts from rest
  --duration T             seconds of data (default 25)
  --start-time T0          stamp of the first sample (default 100)
Sensors:
  --range-noise S          laser range noise sigma, m (default 0.01)
  --odom-noise L           odometry noise level (default 0.02, see docs/simulation.md)
  --odom-rate HZ           odometry and /tf rate (default 25)
  --second-laser           add a rear 270 deg laser on /scan_back (base_laser_back_link)
  --seed N                 random seed (default 1); equal seeds give identical datasets
  --help
Exit status: 0 on success, 2 on bad options, unreadable maps or a path leaving free space.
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

// "x y", "x,y" or "x, y" -> numbers.
std::vector<double> parseNumbers(const std::string& option, std::string text, std::size_t count) {
  for (char& c : text) {
    if (c == ',') c = ' ';
  }
  std::istringstream ss(text);
  std::vector<double> out;
  std::string tok;
  while (ss >> tok) out.push_back(parseNumber(option, tok));
  if (out.size() != count) {
    throw UsageError(option + ": expected " + std::to_string(count) + " numbers, got '" + text +
                     "'");
  }
  return out;
}

std::vector<Eigen::Vector2d> parseWaypoints(const std::string& text) {
  std::vector<Eigen::Vector2d> out;
  std::istringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ';')) {
    if (item.find_first_not_of(" \t") == std::string::npos) continue;
    const auto v = parseNumbers("--waypoints", item, 2);
    out.emplace_back(v[0], v[1]);
  }
  if (out.size() < 2) throw UsageError("--waypoints: need at least 2 points 'x y; x y; ...'");
  return out;
}

std::string quoteArg(const std::string& a) {
  return a.find_first_of(" \t;\"'") == std::string::npos ? a : "\"" + a + "\"";
}

struct Options {
  std::string outdir;
  std::optional<std::string> map;
  bool synthetic = false;
  double map_resolution = 0.05;
  std::string path = "circle";
  std::optional<double> radius;
  std::optional<Eigen::Vector2d> center;
  std::optional<drl::Pose2> initial_pose;
  std::optional<std::vector<Eigen::Vector2d>> waypoints;
  double turn_radius = 0.5;
  bool loop = true;
  double speed = 0.5, angular_max = 0.8, acceleration = 0.5;
  double duration = 25.0, start_time = 100.0;
  double range_noise = 0.01, odom_noise = 0.02, odom_rate = 25.0;
  bool second_laser = false;
  std::uint64_t seed = 1;
  bool path_given = false;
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
    auto nonNegative = [&](double v) {
      if (!(v >= 0.0)) throw UsageError(a + " must be >= 0");
      return v;
    };
    if (a == "--map") {
      o.map = value();
    } else if (a == "--synthetic-map") {
      o.synthetic = true;
    } else if (a == "--map-resolution") {
      o.map_resolution = positive(parseNumber(a, value()));
    } else if (a == "--path") {
      o.path = value();
      o.path_given = true;
      if (o.path != "circle" && o.path != "figure8" && o.path != "waypoints") {
        throw UsageError("--path: expected circle, figure8 or waypoints, got '" + o.path + "'");
      }
    } else if (a == "--radius") {
      o.radius = positive(parseNumber(a, value()));
    } else if (a == "--center") {
      const auto v = parseNumbers(a, value(), 2);
      o.center = Eigen::Vector2d(v[0], v[1]);
    } else if (a == "--initial-pose") {
      const auto v = parseNumbers(a, value(), 3);
      o.initial_pose = drl::makePose2(v[0], v[1], v[2]);
    } else if (a == "--waypoints") {
      o.waypoints = parseWaypoints(value());
    } else if (a == "--turn-radius") {
      o.turn_radius = nonNegative(parseNumber(a, value()));
    } else if (a == "--no-loop") {
      o.loop = false;
    } else if (a == "--speed") {
      o.speed = nonNegative(parseNumber(a, value()));
    } else if (a == "--angular-speed-max") {
      o.angular_max = positive(parseNumber(a, value()));
    } else if (a == "--acceleration") {
      o.acceleration = positive(parseNumber(a, value()));
    } else if (a == "--duration") {
      o.duration = positive(parseNumber(a, value()));
    } else if (a == "--start-time") {
      o.start_time = nonNegative(parseNumber(a, value()));
    } else if (a == "--range-noise") {
      o.range_noise = nonNegative(parseNumber(a, value()));
    } else if (a == "--odom-noise") {
      o.odom_noise = nonNegative(parseNumber(a, value()));
    } else if (a == "--odom-rate") {
      o.odom_rate = positive(parseNumber(a, value()));
    } else if (a == "--second-laser") {
      o.second_laser = true;
    } else if (a == "--seed") {
      const std::string s = value();
      const auto r = std::from_chars(s.data(), s.data() + s.size(), o.seed);
      if (r.ec != std::errc() || r.ptr != s.data() + s.size()) {
        throw UsageError("--seed: expected a non-negative integer, got '" + s + "'");
      }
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
  if (o.waypoints) {
    if (o.path_given && o.path != "waypoints")
      throw UsageError("--waypoints needs --path waypoints");
    o.path = "waypoints";
    if (o.center || o.initial_pose || o.radius) {
      throw UsageError(
          "--waypoints are map coordinates: --center, --radius and --initial-pose do not apply");
    }
  }
  if (o.center && o.initial_pose)
    throw UsageError("give either --center or --initial-pose, not both");
  if (!o.loop && o.path != "waypoints")
    throw UsageError("--no-loop only applies to --path waypoints");
  return o;
}

double defaultRadius(const std::string& path) { return path == "figure8" ? 1.5 : 2.0; }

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
  std::string map_path;
  drl::OccupancyGrid grid;
  std::optional<drl::sim::TrajectoryGenerator> motion;
  double radius = 0.0;
  std::optional<Eigen::Vector2d> center;
  try {
    opt = parseOptions(argc, argv);
    if (opt.synthetic) {
      // Written to OUTDIR only once the simulation succeeded, so a refused path leaves nothing.
      map_path = std::filesystem::absolute(std::filesystem::path(opt.outdir) / "map.yaml")
                     .lexically_normal()
                     .string();
      grid = drl::sim::makeSyntheticRoom(opt.map_resolution);
    } else {
      map_path = std::filesystem::absolute(*opt.map).lexically_normal().string();
      grid = drl::loadOccupancyGrid(map_path);
    }

    radius = opt.radius.value_or(defaultRadius(opt.path));
    auto make_curve = [&](double r) {
      if (opt.path == "circle") return drl::sim::circleCurve(r);
      if (opt.path == "figure8") return drl::sim::figureEightCurve(r);
      return drl::sim::waypointCurve(drl::sim::defaultWaypointLoop(r), opt.turn_radius, true);
    };
    drl::sim::PlanarCurve curve;
    drl::Pose2 placement = drl::Pose2::Identity();
    if (opt.waypoints) {
      curve = drl::sim::waypointCurve(*opt.waypoints, opt.turn_radius, opt.loop);
    } else {
      curve = make_curve(radius);
      if (opt.initial_pose) {
        placement = *opt.initial_pose * curve.startPose().inverse(Eigen::Isometry);
      } else {
        if (opt.center) {
          center = opt.center;
        } else if (opt.synthetic) {
          center = drl::sim::SyntheticRoom::center();
        } else {
          // An unknown map: put the path in its largest open area.
          const drl::sim::ClearanceMap clearance(grid);
          const auto found = drl::sim::findPathPlacement(clearance, make_curve, radius,
                                                         opt.radius ? radius : 0.5, 0.3);
          if (!found) {
            std::ostringstream msg;
            msg << "no free area of " << map_path << " fits a " << opt.path << " of radius ";
            if (opt.radius) {
              msg << radius;
            } else {
              msg << "0.5 to " << radius;
            }
            msg << " m with 0.3 m clearance; give --center and --radius (or --initial-pose)";
            throw UsageError(msg.str());
          }
          center = found->center;
          radius = found->radius;
          curve = make_curve(radius);
        }
        placement = drl::makePose2(center->x(), center->y(), 0.0);
      }
    }
    drl::sim::SpeedLimits limits;
    limits.linear = opt.speed;
    limits.angular = opt.angular_max;
    limits.acceleration = opt.acceleration;
    motion.emplace(std::move(curve), placement, limits, opt.duration);
  } catch (const drl::Error& e) {
    std::cerr << "drl_simulate: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "drl_simulate: " << e.what() << "\n";
    return 2;
  }

  drl::sim::SimulationConfig config;
  config.start_time = opt.start_time;
  config.duration = opt.duration;
  config.odometry_rate = opt.odom_rate;
  config.seed = opt.seed;
  config.odometry_noise = drl::sim::OdometryNoise::fromLevel(opt.odom_noise);
  config.lasers = {drl::sim::frontLaser()};
  if (opt.second_laser) config.lasers.push_back(drl::sim::rearLaser());
  for (auto& l : config.lasers) l.model.range_noise_sigma = opt.range_noise;
  config.source = "drl_simulate";
  for (int i = 1; i < argc; ++i) config.source += " " + quoteArg(argv[i]);

  drl::Dataset dataset;
  try {
    dataset = drl::sim::simulateDataset(grid, drl::sim::motionOf(*motion), config);
  } catch (const drl::sim::FreeSpaceError& e) {
    std::cerr << "drl_simulate: " << e.what() << " (map " << map_path
              << "); choose another --center/--radius (or --initial-pose), a smaller path or a "
                 "shorter --duration\n";
    return 2;
  } catch (const drl::Error& e) {
    std::cerr << "drl_simulate: " << e.what() << "\n";
    return 2;
  }
  const double sim_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();

  try {
    std::filesystem::create_directories(opt.outdir);
    if (opt.synthetic) {
      drl::sim::writeOccupancyGrid(grid, map_path);
      // The simulation must have seen exactly the cells a consumer of map.yaml will load.
      const drl::OccupancyGrid back = drl::loadOccupancyGrid(map_path);
      if (back.cells != grid.cells || back.resolution != grid.resolution ||
          back.origin.matrix() != grid.origin.matrix()) {
        throw drl::Error("internal error: " + map_path +
                         " does not load back as the simulated map");
      }
    }
    drl::writeDataset(dataset, opt.outdir);
    const drl::Pose2 start = motion->pose(0.0);
    const std::string info_path = (std::filesystem::path(opt.outdir) / "simulation.txt").string();
    std::ofstream info(info_path);
    info.precision(10);
    info << "# drl_simulate parameters, one 'key value...' per line\n"
         << "initial_pose " << start.translation().x() << " " << start.translation().y() << " "
         << drl::yawOf(start) << "\n"
         << "map " << map_path << "\n"
         << "seed " << opt.seed << "\n"
         << "path " << opt.path << (opt.waypoints ? " (explicit waypoints)" : "") << "\n";
    if (center) info << "center " << center->x() << " " << center->y() << "\n";
    if (!opt.waypoints) info << "radius " << radius << "\n";
    info << "speed " << opt.speed << "\n"
         << "angular_speed_max " << opt.angular_max << "\n"
         << "acceleration " << opt.acceleration << "\n"
         << "duration " << opt.duration << "\n"
         << "start_time " << opt.start_time << "\n"
         << "odometry_rate " << opt.odom_rate << "\n"
         << "range_noise " << opt.range_noise << "\n"
         << "odom_noise " << opt.odom_noise << "\n"
         << "lasers";
    for (const auto& l : config.lasers) info << " " << l.topic;
    info << "\n";
    info.close();
    if (!info) throw drl::Error("error writing " + info_path);
  } catch (const std::exception& e) {
    std::cerr << "drl_simulate: " << e.what() << "\n";
    return 1;
  }
  const double total_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  const drl::Pose2 start = motion->pose(0.0);
  std::cout << "drl_simulate: " << opt.duration << " s of " << opt.path << " path on " << map_path
            << "\n  start pose " << start.translation().x() << " " << start.translation().y() << " "
            << drl::yawOf(start) << "\n";
  for (const auto& [topic, scans] : dataset.scans) {
    std::cout << "  " << topic << ": " << scans.size() << " scans\n";
  }
  for (const auto& [topic, odom] : dataset.odometry) {
    std::cout << "  " << topic << ": " << odom.size() << " odometry samples\n";
  }
  std::cout << "  ground truth: " << dataset.ground_truth.size() << " poses\n"
            << "  wrote " << opt.outdir << " in " << total_seconds << " s (simulation "
            << sim_seconds << " s)\n";
  return 0;
}
