// The shortest replay program: a dataset (tools/rosbag_to_dataset's format) replayed through
// the ready-made 3 DoF localizer with branch-and-bound global localization, no initial pose.
// The localizer and its map loading are compiled once, in
// examples/shared/ready_made_localizers.cpp (drl/adapters/ready_made.hpp), and the dataset
// replay in the project's drl_replay library, so this file compiles only its own code:
// scripts/measure_include_cost.sh times it against a file that includes only <Eigen/Dense>.
//
// Usage: replay_ready_made DATASET MAP_YAML SCAN_TOPIC
#include <cstdio>
#include <drl/adapters/ready_made.hpp>
#include <drl/replay/dataset.hpp>
#include <drl/replay/scan_replay.hpp>
#include <exception>

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: %s DATASET MAP_YAML SCAN_TOPIC\n", argv[0]);
    return 2;
  }
  try {
    const drl::PlanarPipelineConfig config;
    auto localizer = drl::loadReadyLocalizer<drl::ReadyPlanarGlobalLocalizer>(argv[2], config);
    const drl::Dataset data = drl::readDataset(argv[1]);
    drl::ScanReplay replay(data, {argv[3]}, config.assembly);
    std::size_t accepted = 0;
    for (std::size_t k = 0; k < replay.size(); ++k) {
      const drl::ReplayInput in = replay.input(k);
      accepted += localizer.update(*in.cloud, in.odometry, in.stamp).accepted() ? 1u : 0u;
    }
    std::printf("%zu of %zu scans accepted\n", accepted, replay.size());
  } catch (const std::exception& e) {  // drl::Error (bad file, key or value) and the rest
    std::fprintf(stderr, "replay_ready_made: %s\n", e.what());
    return 1;
  }
  return std::ferror(stdout) || std::fflush(stdout) != 0 ? 1 : 0;
}
