// What a user's program that replays a dataset through the ready-made 3 DoF localizer with
// branch-and-bound global localization compiles (scripts/measure_include_cost.sh times it
// against eigen_only.cpp).
#include <cstdio>
#include <drl/adapters/yaml_occupancy_grid.hpp>
#include <drl/global/branch_and_bound_2d.hpp>
#include <drl/pipeline/planar_localizer.hpp>
#include <drl/replay/dataset.hpp>
#include <drl/replay/scan_replay.hpp>

int main(int argc, char** argv) {
  if (argc < 4) return 2;
  using Localizer = drl::PlanarLocalizer<drl::PointToLine, drl::PointToPoint, drl::BranchAndBound2D>;
  const drl::PlanarPipelineConfig config;
  auto localizer = drl::makePlanarLocalizer<Localizer>(drl::loadOccupancyGrid(argv[2]), config);
  const drl::Dataset data = drl::readDataset(argv[1]);
  drl::ScanReplay replay(data, {argv[3]}, config.assembly);
  std::size_t accepted = 0;
  for (std::size_t k = 0; k < replay.size(); ++k) {
    const drl::ReplayInput in = replay.input(k);
    accepted += localizer.update(*in.cloud, in.odometry, in.stamp).accepted() ? 1u : 0u;
  }
  std::printf("%zu of %zu scans accepted\n", accepted, replay.size());
  return 0;
}
