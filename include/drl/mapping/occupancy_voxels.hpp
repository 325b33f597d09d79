#pragma once
// drl's own 3D occupancy store: log-odds per voxel in one open-addressing hash table
// (drl/core/voxel_table.hpp), with OctoMap's sensor model (drl/mapping/map_update_config.hpp).
// It holds what OctoMap's OcTree holds at its finest level, without the tree: a lookup or an
// update is one hash probe instead of a descent through 16 levels, and memory follows the
// voxels observed, not a bounding box. No pruning (merging eight equal children): the table
// already stores only the voxels a ray touched.
//
// The store contract OccupancyVoxelUpdater needs (drl::adapters' OctoMap store has it too):
//   double resolution() const;
//   VoxelState state(const VoxelKey&) const;
//   VoxelState add(const VoxelKey&, float log_odds_delta);  clamped; the state after
//   VoxelTransition score(const VoxelKey&, float delta);     the same, the states before and after
//   void seedOccupied(const VoxelKey&);   a loaded map's occupied voxel
//   std::size_t size() const;             voxels known (free or occupied)

#include <Eigen/Core>
#include <algorithm>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "drl/core/error.hpp"
#include "drl/core/voxel_table.hpp"
#include "drl/mapping/map_update_config.hpp"

namespace drl {

/// Integer voxel coordinates: floor(p / resolution) per axis.
using VoxelKey = Eigen::Matrix<std::int32_t, 3, 1>;

enum class VoxelState : std::uint8_t { Unknown, Free, Occupied };

/// A voxel's state before and after one score.
struct VoxelTransition {
  VoxelState before, after;
};

template <class S>
concept OccupancyVoxelStore = requires(S& s, const S& cs, const VoxelKey& k) {
  { cs.resolution() } -> std::convertible_to<double>;
  { cs.state(k) } -> std::same_as<VoxelState>;
  { s.add(k, 0.0f) } -> std::same_as<VoxelState>;
  { s.score(k, 0.0f) } -> std::same_as<VoxelTransition>;
  s.seedOccupied(k);
  { cs.size() } -> std::convertible_to<std::size_t>;
};

/// The log-odds thresholds of an OccupancyModel, as floats.
struct LogOddsModel {
  float hit = 0, miss = 0, clamp_min = 0, clamp_max = 0, occupied = 0, map_occupied = 0;

  explicit LogOddsModel(const OccupancyModel& m = {})
      : hit(static_cast<float>(OccupancyModel::logit(m.hit))),
        miss(static_cast<float>(OccupancyModel::logit(m.miss))),
        clamp_min(static_cast<float>(OccupancyModel::logit(m.clamp_min))),
        clamp_max(static_cast<float>(OccupancyModel::logit(m.clamp_max))),
        occupied(static_cast<float>(OccupancyModel::logit(m.occupied_threshold))),
        map_occupied(
            std::max(static_cast<float>(OccupancyModel::logit(m.map_occupied)), occupied)) {}
  VoxelState stateOf(float log_odds) const {
    return log_odds >= occupied ? VoxelState::Occupied : VoxelState::Free;
  }
};

class HashedOccupancyVoxels {
 public:
  HashedOccupancyVoxels() = default;
  /// Voxels of model.resolution; throws drl::Error naming the parameter of an invalid model.
  explicit HashedOccupancyVoxels(const OccupancyModel& model)
      : model_((model.validate(), model)), resolution_(model.resolution) {}

  double resolution() const { return resolution_; }
  std::size_t size() const { return log_odds_.size(); }
  std::size_t memoryBytes() const {
    return index_.memoryBytes() + log_odds_.capacity() * sizeof(float);
  }

  VoxelState state(const VoxelKey& k) const {
    const auto i = index_.find(k);
    return i == VoxelTable<VoxelKey>::kNone ? VoxelState::Unknown : model_.stateOf(log_odds_[i]);
  }
  /// Log-odds of a known voxel, 0 (p = 0.5) for an unknown one.
  float logOdds(const VoxelKey& k) const {
    const auto i = index_.find(k);
    return i == VoxelTable<VoxelKey>::kNone ? 0.0f : log_odds_[i];
  }

  VoxelState add(const VoxelKey& k, float delta) {
    float& l = slot(k);
    l = std::clamp(l + delta, model_.clamp_min, model_.clamp_max);
    return model_.stateOf(l);
  }
  /// add() that also says the state before, in one probe (the occupancy updater's step).
  VoxelTransition score(const VoxelKey& k, float delta) {
    const auto [i, inserted] = index_.insert(k, static_cast<std::uint32_t>(log_odds_.size()));
    if (inserted) log_odds_.push_back(0.0f);  // unknown: p = 0.5
    float& l = log_odds_[i];
    const VoxelState before = inserted ? VoxelState::Unknown : model_.stateOf(l);
    l = std::clamp(l + delta, model_.clamp_min, model_.clamp_max);
    return {before, model_.stateOf(l)};
  }
  void seedOccupied(const VoxelKey& k) { slot(k) = model_.map_occupied; }

  /// Calls f(key, log_odds) for every known voxel.
  template <class F>
  void forEach(F&& f) const {
    index_.forEach([&](const VoxelKey& k, std::uint32_t i) { f(k, log_odds_[i]); });
  }

 private:
  float& slot(const VoxelKey& k) {
    const auto [i, inserted] = index_.insert(k, static_cast<std::uint32_t>(log_odds_.size()));
    if (inserted) log_odds_.push_back(0.0f);  // unknown: p = 0.5
    return log_odds_[i];
  }

  LogOddsModel model_;
  double resolution_ = 0.05;
  VoxelTable<VoxelKey> index_;
  std::vector<float> log_odds_;
};

}  // namespace drl
