#pragma once
// OctoMap as the 3D occupancy store of OccupancyVoxelUpdater (the drl::octomap component): an
// octomap::OcTree (Hornung et al., "OctoMap", Autonomous Robots 2013) with the sensor model of
// the map_update parameters (hit / miss as the updater's log-odds steps, clamping, occupancy
// threshold), so the map being updated can be saved as an OctoMap file and opened with
// OctoMap's tools (octovis) or octomap_server. drl's own store
// (drl/mapping/occupancy_voxels.hpp) holds the same voxels in a hash table and is faster;
// this one is for interoperability.
//
// Keys: drl's voxel key k (floor(p / resolution)) is OctoMap's key k + 2^15 at the finest
// level (OcTreeKey, 16 bits per axis): the two agree voxel for voxel. Voxels beyond OctoMap's
// range (|k| >= 2^15, 1.6 km at 5 cm) stay unknown.

#include <octomap/OcTree.h>

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>

#include "drl/core/error.hpp"
#include "drl/io/map_server_writer.hpp"
#include "drl/mapping/map_update_config.hpp"
#include "drl/mapping/occupancy_voxels.hpp"

namespace drl {

/// An OcTree's sensor model set from the map_update parameters: hit / miss, clamping and the
/// occupancy threshold (the resolution is the tree's constructor's).
inline void configureOcTree(octomap::OcTree& tree, const OccupancyModel& model) {
  tree.setProbHit(model.hit);
  tree.setProbMiss(model.miss);
  tree.setClampingThresMin(model.clamp_min);
  tree.setClampingThresMax(model.clamp_max);
  tree.setOccupancyThres(model.occupied_threshold);
}

/// drl's voxel key as OctoMap's finest-level key (k + 2^15 per axis); false beyond OctoMap's
/// 16-bit range.
inline bool toOctoMapKey(const VoxelKey& k, octomap::OcTreeKey& key) {
  constexpr std::int32_t kHalf = 1 << 15;  // OcTree's tree_max_val at 16 levels
  for (int a = 0; a < 3; ++a) {
    if (k[a] < -kHalf || k[a] >= kHalf) return false;
    key[static_cast<unsigned>(a)] = static_cast<octomap::key_type>(k[a] + kHalf);
  }
  return true;
}

/// OctoMap's finest-level key as drl's voxel key.
inline VoxelKey fromOctoMapKey(const octomap::OcTreeKey& key) {
  constexpr std::int32_t kHalf = 1 << 15;
  return VoxelKey(key[0] - kHalf, key[1] - kHalf, key[2] - kHalf);
}

class OctoMapOccupancyVoxels {
 public:
  /// Voxels of model.resolution; throws drl::Error naming the parameter of an invalid model.
  /// (The tree is held by pointer: OcTree can be neither moved nor assigned.)
  explicit OctoMapOccupancyVoxels(const OccupancyModel& model = {})
      : tree_(std::make_unique<octomap::OcTree>((model.validate(), model.resolution))),
        log_odds_(model) {
    configureOcTree(*tree_, model);
  }

  double resolution() const { return tree_->getResolution(); }
  std::size_t size() const { return tree_->getNumLeafNodes(); }
  const octomap::OcTree& tree() const { return *tree_; }

  VoxelState state(const VoxelKey& k) const {
    octomap::OcTreeKey key;
    if (!toOctoMapKey(k, key)) return VoxelState::Unknown;
    const octomap::OcTreeNode* node = tree_->search(key);
    if (node == nullptr) return VoxelState::Unknown;
    return tree_->isNodeOccupied(node) ? VoxelState::Occupied : VoxelState::Free;
  }
  VoxelState add(const VoxelKey& k, float delta) {
    octomap::OcTreeKey key;
    if (!toOctoMapKey(k, key)) return VoxelState::Unknown;
    // OcTree::updateNode clamps to the tree's thresholds, set from the same model.
    const octomap::OcTreeNode* node = tree_->updateNode(key, delta);
    return tree_->isNodeOccupied(node) ? VoxelState::Occupied : VoxelState::Free;
  }
  VoxelTransition score(const VoxelKey& k, float delta) {
    const VoxelState before = state(k);
    return {before, add(k, delta)};
  }
  void seedOccupied(const VoxelKey& k) { setLogOdds(k, log_odds_.map_occupied); }
  /// Sets one voxel's log-odds (clamped by the tree), e.g. to copy another store.
  void setLogOdds(const VoxelKey& k, float log_odds) {
    octomap::OcTreeKey key;
    if (toOctoMapKey(k, key)) tree_->setNodeValue(key, log_odds);
  }

  /// Saves the tree as an OctoMap file: `.ot` keeps the log-odds (OcTree::write; the file
  /// does not hold the thresholds, so a reader classifies them with its own, OctoMap's
  /// default 0.5), `.bt` the occupied / free state of each voxel under this model's
  /// threshold (OctoMap's compact binary format). Written to a
  /// temporary next to `path` and renamed into place; throws drl::Error naming the file.
  void save(const std::filesystem::path& path) const {
    const std::string ext = path.extension().string();
    if (ext != ".ot" && ext != ".bt")
      throw Error("cannot write '" + path.string() + "': an OctoMap file ends in .ot or .bt");
    const std::filesystem::path temporary = path.string() + ".tmp" + ext;
    const bool written = ext == ".ot" ? tree_->write(temporary.string())
                                      : tree_->writeBinaryConst(temporary.string());
    if (!written) {
      std::error_code ec;
      std::filesystem::remove(temporary, ec);
      throw Error("cannot write '" + path.string() + "'");
    }
    detail::commitFile(temporary, path);
  }

 private:
  std::unique_ptr<octomap::OcTree> tree_;
  LogOddsModel log_odds_;
};

/// drl's hashed occupancy voxels saved as an OctoMap file (.ot with their log-odds, .bt with
/// their state; see OctoMapOccupancyVoxels::save), e.g. the map drl_localize_3d
/// --map-update occupancy built, to open in octovis or serve with octomap_server.
inline void saveOctoMap(const HashedOccupancyVoxels& voxels, const OccupancyModel& model,
                        const std::filesystem::path& path) {
  OctoMapOccupancyVoxels tree(model);
  voxels.forEach([&](const VoxelKey& k, float log_odds) { tree.setLogOdds(k, log_odds); });
  tree.save(path);
}

}  // namespace drl
