// Map update in 6 DoF (paper section 2.6): the occupancy voxel updater, with drl's hashed
// voxels and with OctoMap's OcTree as the store.
#include <catch2/catch.hpp>
#include <cmath>
#include <drl/mapping/occupancy_voxel_updater.hpp>
#include <drl/mapping/occupancy_voxels.hpp>
#include <drl/search/spatial_map.hpp>
#include <drl/search/voxel_hash.hpp>
#include <filesystem>
#include <memory>
#include <random>
#include <utility>
#include <vector>

#include "test_support.hpp"
#ifdef DRL_HAVE_OCTOMAP
#include <drl/adapters/octomap_occupancy.hpp>
#endif

namespace test_map_update_3d {

namespace {

constexpr float kVoxel = 0.05f;  // OccupancyModel::resolution

}  // namespace

TEST_CASE("occupancy voxels: the hashed store and OctoMap's agree, and bad input is refused") {
  // A floor map, and clouds from a sensor above it that see the floor and a wall that is not
  // in the map: the floor stays, the wall's voxels fill, the space before them is cleared
  // (the floor behind the wall, x > 2.5, is hidden from the sensor and not in the clouds).
  // The floor returns are dense, as a depth camera's: about four per voxel, so every floor voxel
  // is hit in every cloud (a sparse cloud leaves floor voxels unhit, and OctoMap's sensor model
  // then erodes them where rays to the far floor cross them).
  drl::SpatialMap<drl::VoxelHash3> map;
  for (int j = 0; j < 60; ++j)
    for (int i = 0; i < 60; ++i) {
      map.points.emplace_back(0.05f * i, 0.05f * j, 0.0f);
      map.normals.emplace_back(0.0f, 0.0f, 1.0f);
    }
  map.search.resolution = 0.04f;
  map.build(0.2f);
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<std::vector<Eigen::Vector3f>> clouds(6);
  for (auto& c : clouds) {
    for (int k = 0; k < 12000; ++k) c.emplace_back(2.5f * u(rng), 3.0f * u(rng), 0.002f * u(rng));
    for (int k = 0; k < 1000; ++k) c.emplace_back(2.5f, 3.0f * u(rng), 0.1f + 0.8f * u(rng));
  }
  clouds[2].push_back(Eigen::Vector3f(NAN, 1.0f, 1.0f));  // never into the map
  const drl::OccupancyModel model;
  drl::MapUpdate<Eigen::Vector3f> update;
  update.sensor_origin = Eigen::Vector3d(0.5, 1.5, 1.5);
  auto run = [&](auto store) {
    drl::SpatialMap<drl::VoxelHash3> m = map;
    drl::OccupancyVoxelUpdater<decltype(store)> updater(std::move(store), model);
    for (const auto& c : clouds) {
      update.cloud = c;
      updater.update(m, update);
    }
    for (const Eigen::Vector3f& p : m.points) REQUIRE(p.allFinite());
    return std::make_pair(std::move(updater), std::move(m));
  };
  auto hashed_run = run(drl::HashedOccupancyVoxels(model));
  const auto& hashed = hashed_run.first;
  const auto& hashed_map = hashed_run.second;
  CHECK(hashed.voxelsAdded() > 0);
  CHECK(hashed.pointsAdded() > 0);  // the wall
  CHECK(hashed_map.points.size() > map.points.size());
  std::size_t floor_kept = 0;
  for (const Eigen::Vector3f& p : map.points) {
    const drl::Nearest n = hashed_map.search.nearest(p);
    floor_kept += n.found() && n.squared_distance < 1e-12f;
  }
  CHECK(floor_kept == map.points.size());  // seen from above, the floor is never grazed
#ifdef DRL_HAVE_OCTOMAP
  auto octo_run = run(drl::OctoMapOccupancyVoxels(model));
  const auto& octo = octo_run.first;
  const auto& octo_map = octo_run.second;
  std::size_t same = 0, known = 0;
  hashed.store().forEach([&](const drl::VoxelKey& k, float) {
    ++known;
    same += octo.store().state(k) == hashed.store().state(k);
  });
  CHECK(known > 0);
  CHECK(same == known);                 // the same updater: the same voxels
  CHECK(octo.store().size() <= known);  // OctoMap prunes equal children
  CHECK(octo_map.points.size() == hashed_map.points.size());
  // Saved files open in OctoMap with the same voxels; a failed save leaves nothing behind.
  const octomap::OcTree& tree = octo.store().tree();
  const std::filesystem::path dir = drl::test::scratchDir("map_update_3d");
  octo.store().save(dir / "scene.ot");
  octo.store().save(dir / "scene.bt");
  std::unique_ptr<octomap::AbstractOcTree> read(
      octomap::AbstractOcTree::read((dir / "scene.ot").string()));
  const auto* full = dynamic_cast<const octomap::OcTree*>(read.get());
  REQUIRE(full != nullptr);
  CHECK(full->getNumLeafNodes() == tree.getNumLeafNodes());
  octomap::OcTree binary(kVoxel);
  REQUIRE(binary.readBinary((dir / "scene.bt").string()));
  std::size_t occupied = 0, occupied_read = 0, agree = 0, leaves = 0;
  for (auto it = tree.begin_leafs(); it != tree.end_leafs(); ++it) {
    const bool occ = tree.isNodeOccupied(*it);
    occupied += occ;
    const octomap::OcTreeNode* n = binary.search(it.getKey());
    ++leaves;
    agree += n != nullptr && binary.isNodeOccupied(n) == occ;
  }
  for (auto it = binary.begin_leafs(); it != binary.end_leafs(); ++it)
    occupied_read += binary.isNodeOccupied(*it);
  CHECK(occupied > 0);
  CHECK(agree == leaves);
  CHECK(occupied_read == occupied);
  CHECK_THROWS_WITH(octo.store().save(dir / "missing" / "scene.bt"),
                    Catch::Contains("missing/scene.bt"));
  CHECK_THROWS_WITH(octo.store().save(dir / "scene.pcd"), Catch::Contains(".ot or .bt"));
  CHECK_FALSE(std::filesystem::exists(dir / "missing"));
  // drl's hashed voxels written as an OctoMap file hold the same log-odds (an .ot file does
  // not carry the sensor model's thresholds: OctoMap reads it with its default 0.5).
  drl::saveOctoMap(hashed.store(), model, dir / "hashed.ot");
  std::unique_ptr<octomap::AbstractOcTree> hashed_read(
      octomap::AbstractOcTree::read((dir / "hashed.ot").string()));
  const auto* hashed_tree = dynamic_cast<const octomap::OcTree*>(hashed_read.get());
  REQUIRE(hashed_tree != nullptr);
  std::size_t same_saved = 0;
  for (auto it = tree.begin_leafs(); it != tree.end_leafs(); ++it) {
    const octomap::OcTreeNode* n = hashed_tree->search(it.getKey());
    same_saved += n != nullptr && std::abs(n->getLogOdds() - it->getLogOdds()) < 1e-5f;
  }
  CHECK(same_saved == leaves);
#endif
  drl::OccupancyModel bad = model;
  bad.resolution = 0.0;
  CHECK_THROWS_WITH(drl::HashedOccupancyVoxels(bad), Catch::Contains("resolution"));
  bad = model;
  bad.hit = 0.4;
  CHECK_THROWS_WITH(drl::HashedOccupancyVoxels(bad), Catch::Contains("hit"));
}

}  // namespace test_map_update_3d
