// drl_simulate: writes a simulated dataset (the format of rosbag_to_dataset) from a map: a
// robot driving a path, noisy wheel odometry, 2D lasers ray-cast into the map with every beam
// at its own time, and exact ground truth. See docs/simulation.md.

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "drl/adapters/yaml_occupancy_grid.hpp"
#include "drl/core/error.hpp"
#include "drl/core/pose.hpp"
#include "drl/replay/dataset.hpp"
#include "drl/sim/dataset_simulator.hpp"
#include "drl/sim/free_space.hpp"
#include "drl/sim/synthetic_map.hpp"
#include "drl/sim/trajectory_generator.hpp"
#include "program_options.hpp"
#include "program_report.hpp"

namespace {

constexpr const char* kProgram = "drl_simulate";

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
};

/// "X Y; X Y; ..." -> at least 2 waypoints (map frame).
std::vector<Eigen::Vector2d> parseWaypoints(const std::string& text) {
  std::vector<Eigen::Vector2d> out;
  std::istringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ';')) {
    if (item.find_first_not_of(" \t") == std::string::npos) continue;
    const auto v = drl::cli::numbers("--waypoints", item, 2);
    out.emplace_back(v[0], v[1]);
  }
  if (out.size() < 2) {
    throw CLI::ValidationError("--waypoints", "need at least 2 points 'x y; x y; ...'");
  }
  return out;
}

void addOptions(CLI::App& app, Options& o) {
  using drl::cli::nonNegative;
  using drl::cli::positive;
  app.option_defaults()->always_capture_default();
  app.add_option("OUTDIR", o.outdir, "folder the dataset is written to")->required();

  app.option_defaults()->group("Map (default: --synthetic-map)");
  auto* map = app.add_option_function<std::string>(
                     "--map", [&o](const std::string& s) { o.map = s; }, "a ROS map_server map")
                  ->type_name("FILE.yaml");
  app.add_flag("--synthetic-map", o.synthetic,
               "the built-in 12 x 8 m room; also writes OUTDIR/map.yaml + map.pgm")
      ->excludes(map);
  app.add_option("--map-resolution", o.map_resolution, "cell size of the synthetic map (m)")
      ->check(positive());

  app.option_defaults()->group("Path (must stay in free space)");
  app.add_option("--path", o.path, "circle, figure8 or waypoints")
      ->check(CLI::IsMember({"circle", "figure8", "waypoints"}));
  app.add_option_function<double>(
         "--radius", [&o](double r) { o.radius = r; },
         "circle radius; figure8: lobes 4R x 2R in all; waypoints: loop of 5 x 3.5 m scaled by "
         "R/2 (defaults 2, 1.5, 2)")
      ->check(positive());
  drl::cli::addNumbers(
      app, "--center", 2,
      [&o](const std::vector<double>& v) { o.center = Eigen::Vector2d(v[0], v[1]); },
      "centre of the path in the map frame")
      ->type_name("\"X Y\"");
  drl::cli::addPose(app, "--initial-pose", o.initial_pose,
                    "start pose of base_footprint instead (circle: turning left)");
  app.add_option_function<std::string>(
         "--waypoints", [&o](const std::string& s) { o.waypoints = parseWaypoints(s); },
         "explicit waypoints (map frame), implies --path waypoints")
      ->type_name("\"X Y; X Y; ...\"");
  app.add_option("--turn-radius", o.turn_radius, "waypoint corner radius (m)")
      ->check(nonNegative());
  app.add_flag_function(
      "--no-loop", [&o](std::int64_t) { o.loop = false; },
      "waypoints: stop at the last waypoint instead of looping");

  app.option_defaults()->group("Motion");
  app.add_option("--speed", o.speed, "cruise speed, m/s")->check(nonNegative());
  app.add_option("--angular-speed-max", o.angular_max,
                 "rad/s; the robot slows down in tighter turns")
      ->check(positive());
  app.add_option("--acceleration", o.acceleration, "m/s^2; the robot starts from rest")
      ->check(positive());
  app.add_option("--duration", o.duration, "seconds of data")->check(positive());
  app.add_option("--start-time", o.start_time, "stamp of the first sample")->check(nonNegative());

  app.option_defaults()->group("Sensors");
  app.add_option("--range-noise", o.range_noise, "laser range noise sigma, m")
      ->check(nonNegative());
  app.add_option("--odom-noise", o.odom_noise, "odometry noise level (see docs/simulation.md)")
      ->check(nonNegative());
  app.add_option("--odom-rate", o.odom_rate, "odometry and /tf rate, Hz")->check(positive());
  app.add_flag("--second-laser", o.second_laser,
               "add a rear 270 deg laser on /scan_back (base_laser_back_link)");
  app.add_option("--seed", o.seed, "random seed; equal seeds give identical datasets");
}

/// The checks between options that CLI11 cannot express; throws drl::cli::BadInput.
void checkOptions(Options& o, bool path_given) {
  if (!o.map) o.synthetic = true;
  if (o.waypoints) {
    if (path_given && o.path != "waypoints")
      throw drl::cli::BadInput("--waypoints needs --path waypoints");
    o.path = "waypoints";
    if (o.center || o.initial_pose || o.radius) {
      throw drl::cli::BadInput(
          "--waypoints are map coordinates: --center, --radius and --initial-pose do not apply");
    }
  }
  if (o.center && o.initial_pose)
    throw drl::cli::BadInput("give either --center or --initial-pose, not both");
  if (!o.loop && o.path != "waypoints")
    throw drl::cli::BadInput("--no-loop only applies to --path waypoints");
}

double defaultRadius(const std::string& path) { return path == "figure8" ? 1.5 : 2.0; }

}  // namespace

static int run(int argc, char** argv) {
  Options opt;
  CLI::App app{
      "Writes a simulated drl dataset into OUTDIR: /tf (odom -> base_footprint at the odometry "
      "rate, static base_footprint -> laser), /odom, /scan (and /scan_back), exact ground truth "
      "in the map frame, and OUTDIR/simulation.txt with the parameters used.",
      kProgram};
  addOptions(app, opt);
  app.footer(
      "Without --center/--initial-pose: the synthetic room's centre (6, 4); for --map files, the "
      "largest free area is searched (0.3 m clearance, radius 2 down to 0.5 m unless --radius).\n"
      "Exit status: 0 on success, 2 on bad options, unreadable maps or a path leaving free "
      "space, 1 on a write error.");
  if (const auto code = drl::cli::parse(app, argc, argv)) return *code;
  const auto wall_start = std::chrono::steady_clock::now();
  std::string map_path;
  drl::OccupancyGrid grid;
  std::optional<drl::sim::TrajectoryGenerator> motion;
  double radius = 0.0;
  std::optional<Eigen::Vector2d> center;
  try {
    checkOptions(opt, app.count("--path") > 0);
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
            throw drl::cli::BadInput(msg.str());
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
  } catch (const std::exception& e) {
    return drl::cli::reportBadInput(kProgram, e.what());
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
  config.source = drl::cli::commandLine(kProgram, argc, argv);

  drl::Dataset dataset;
  try {
    dataset = drl::sim::simulateDataset(grid, drl::sim::motionOf(*motion), config);
  } catch (const drl::sim::FreeSpaceError& e) {
    std::cerr << "drl_simulate: " << e.what() << " (map " << map_path
              << "); choose another --center/--radius (or --initial-pose), a smaller path or a "
                 "shorter --duration\n";
    return 2;
  } catch (const drl::Error& e) {
    return drl::cli::reportBadInput(kProgram, e.what());
  }
  const double sim_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();

  try {
    std::filesystem::create_directories(opt.outdir);
    if (opt.synthetic) {
      drl::writeOccupancyGrid(grid, map_path);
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
    drl::cli::writeParameterFile(info_path, kProgram, [&](std::ostream& info) {
      info << "initial_pose " << start.translation().x() << " " << start.translation().y() << " "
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
    });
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

// The summary on standard output is part of the result: a failed write (a full disk, a closed
// pipe) is an error, never exit 0 with the output lost.
int main(int argc, char** argv) { return drl::cli::finishStdout("drl_simulate", run(argc, argv)); }
