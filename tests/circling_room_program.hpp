#pragma once
// The dataset the drl_localize program tests replay: the synthetic room (5 cm cells), the
// robot circling its centre (radius 1.5 m, 12 s at 8 Hz, NAV350-like laser, noisy odometry),
// written to a scratch directory, and a runner for drl_localize on it.
#include <sys/wait.h>

#include <catch2/catch.hpp>
#include <cstdlib>
#include <drl/replay/dataset.hpp>
#include <drl/sim/dataset_simulator.hpp>
#include <drl/sim/synthetic_map.hpp>
#include <drl/sim/trajectory_generator.hpp>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>

#include "test_support.hpp"

namespace drl::test {

struct CirclingRoomRun {
  OccupancyGrid world;
  Dataset data;
  std::filesystem::path dir;  // the dataset is dir / "dataset"
  std::string start_pose;     // the ground truth's first pose as --initial-pose "x y yaw"

  /// Runs drl_localize on the dataset with `arguments` (shell-quoted by the caller) and
  /// --quiet, its output logged with UNSCOPED_INFO; its exit status (-1 if it did not exit).
  int localize(const std::string& arguments) const {
    const std::string exe = std::string(DRL_BINARY_DIR) + "/examples/drl_localize";
    const std::string command = "'" + exe + "' --dataset '" + (dir / "dataset").string() + "' " +
                                arguments + " --quiet > '" + (dir / "out.txt").string() + "' 2>&1";
    const int status = std::system(command.c_str());
    std::ifstream out(dir / "out.txt");
    std::stringstream text;
    text << out.rdbuf();
    UNSCOPED_INFO(command << "\n" << text.str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
};

/// The circling run written to scratch directory `name`; `edit_world` may change the room
/// the scans are simulated in (e.g. open a door in it).
inline CirclingRoomRun circlingRoomRun(const std::string& name,
                                       const std::function<void(OccupancyGrid&)>& edit_world = {}) {
  CirclingRoomRun run;
  run.world = sim::makeSyntheticRoom(0.05);
  if (edit_world) edit_world(run.world);
  const sim::TrajectoryGenerator path(sim::circleCurve(1.5), makePose2(6.0, 2.5, 0.0),
                                      sim::SpeedLimits{}, 12.0);
  sim::SimulationConfig config;
  config.duration = 12.0;
  run.data = sim::simulateDataset(run.world, sim::motionOf(path), config);
  run.dir = scratchDir(name);
  writeDataset(run.data, (run.dir / "dataset").string());
  const StampedPose& start = run.data.ground_truth.front();
  std::ostringstream pose;
  pose.precision(17);
  pose << start.pose.translation().x() << ' ' << start.pose.translation().y() << ' '
       << yawOf(toPose2(start.pose));
  run.start_pose = pose.str();
  return run;
}

}  // namespace drl::test
