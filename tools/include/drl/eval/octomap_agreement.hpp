#pragma once
// How far drl's hashed occupancy voxels hold the map a plain OctoMap OcTree built from the same
// clouds (bench_map_update prints it; test_map_update_3d asserts it for ray_rules octomap):
// voxels compared state for state (unknown / free / occupied), pruned OctoMap leaves counted
// as the voxels they stand for.

#include <octomap/OcTree.h>

#include <cstddef>

#include "drl/adapters/octomap_occupancy.hpp"
#include "drl/mapping/occupancy_voxels.hpp"

namespace drl::eval {

struct OctoMapAgreement {
  std::size_t drl_known = 0;         // voxels drl's store knows
  std::size_t octomap_known = 0;     // voxels the tree knows (its leaves, expanded)
  std::size_t same = 0;              // of drl's, in the tree's state
  std::size_t only_drl = 0;          // of drl's, unknown to the tree
  std::size_t octomap_occupied = 0;  // the tree's occupied finest-level leaves
  std::size_t occupied_in_drl = 0;   // of those, occupied in drl
  /// Voxels either knows.
  std::size_t either() const { return octomap_known + only_drl; }
};

inline OctoMapAgreement compareWithOctoMap(const HashedOccupancyVoxels& voxels,
                                           const octomap::OcTree& tree) {
  OctoMapAgreement a;
  voxels.forEach([&](const VoxelKey& k, float) {
    ++a.drl_known;
    octomap::OcTreeKey key;
    const octomap::OcTreeNode* n = toOctoMapKey(k, key) ? tree.search(key) : nullptr;
    const VoxelState theirs = n == nullptr             ? VoxelState::Unknown
                              : tree.isNodeOccupied(n) ? VoxelState::Occupied
                                                       : VoxelState::Free;
    a.same += theirs == voxels.state(k);
    a.only_drl += theirs == VoxelState::Unknown;
  });
  for (auto it = tree.begin_leafs(); it != tree.end_leafs(); ++it) {
    const unsigned below = tree.getTreeDepth() - it.getDepth();  // pruned: 8^below voxels
    a.octomap_known += std::size_t{1} << (3 * below);
    if (!tree.isNodeOccupied(*it) || below != 0) continue;
    ++a.octomap_occupied;
    a.occupied_in_drl += voxels.state(fromOctoMapKey(it.getKey())) == VoxelState::Occupied;
  }
  return a;
}

}  // namespace drl::eval
