// Map update in 6 DoF (paper section 2.6): the occupancy voxel updater, with drl's hashed
// voxels and with OctoMap's OcTree as the store.
#include <array>
#include <catch2/catch.hpp>
#include <cmath>
#include <drl/io/octomap_file_check.hpp>
#include <drl/mapping/occupancy_voxel_updater.hpp>
#include <drl/mapping/occupancy_voxels.hpp>
#include <drl/search/spatial_map.hpp>
#include <drl/search/voxel_hash.hpp>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <random>
#include <set>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "test_support.hpp"
#ifdef DRL_HAVE_OCTOMAP
#include <drl/adapters/octomap_map_file.hpp>
#include <drl/adapters/octomap_occupancy.hpp>
#include <drl/eval/octomap_agreement.hpp>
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

#ifdef DRL_HAVE_OCTOMAP
namespace {

/// Where a ray from o along unit d first meets the room [0, 4] x [0, 3] x [0, 2.5] from
/// inside (its walls, floor and ceiling) or the cabinet [2.2, 2.8] x [1.0, 1.6] x [0, 1.2]
/// in it: slab tests.
Eigen::Vector3f roomReturn(const Eigen::Vector3f& o, const Eigen::Vector3f& d) {
  const Eigen::Vector3f room(4.0f, 3.0f, 2.5f), lo(2.2f, 1.0f, 0.0f), hi(2.8f, 1.6f, 1.2f);
  float exit = INFINITY, enter = 0.0f, leave = INFINITY;
  for (int a = 0; a < 3; ++a) {
    if (d[a] != 0.0f) exit = std::min(exit, ((d[a] > 0.0f ? room[a] : 0.0f) - o[a]) / d[a]);
    const float t1 = (lo[a] - o[a]) / d[a], t2 = (hi[a] - o[a]) / d[a];
    enter = std::max(enter, std::min(t1, t2));
    leave = std::min(leave, std::max(t1, t2));
  }
  return o + d * (enter <= leave ? std::min(enter, exit) : exit);
}

/// A depth frame of the room: 120 x 90 rays over a 70 x 55 degree view from o, looking along
/// `yaw`, 15 degrees down.
std::vector<Eigen::Vector3f> roomFrame(const Eigen::Vector3f& o, float yaw) {
  std::vector<Eigen::Vector3f> cloud;
  for (int r = 0; r < 90; ++r)
    for (int c = 0; c < 120; ++c) {
      const float az = yaw + (c / 119.0f - 0.5f) * 1.22f;
      const float el = -0.26f + (r / 89.0f - 0.5f) * 0.96f;
      const Eigen::Vector3f d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                              std::sin(el));
      cloud.push_back(roomReturn(o, d));
    }
  return cloud;
}

}  // namespace

TEST_CASE("occupancy voxels: ray_rules octomap builds OcTree::insertPointCloud's map") {
  // Eight frames of a furnished room from four places, into drl's hashed voxels (integrate:
  // the voxel map alone) and into a plain OcTree with insertPointCloud and discretize, the
  // same sensor model and a 3 m range (the room's far walls are beyond it from most places).
  drl::OccupancyModel model;
  model.max_range = 3.0;
  model.ray_rules = drl::RayRules::OctoMap;
  drl::OccupancyVoxelUpdater<drl::HashedOccupancyVoxels> updater(drl::HashedOccupancyVoxels(model),
                                                                 model);
  octomap::OcTree tree(model.resolution);
  drl::configureOcTree(tree, model);
  const std::array<std::pair<Eigen::Vector3f, float>, 8> views = {{
      {{0.5f, 0.5f, 1.2f}, 0.6f},
      {{0.5f, 0.5f, 1.2f}, 1.2f},
      {{3.5f, 0.6f, 1.4f}, 2.4f},
      {{3.5f, 0.6f, 1.4f}, 1.8f},
      {{3.4f, 2.5f, 1.0f}, -2.4f},
      {{1.0f, 2.6f, 1.6f}, -0.7f},
      {{1.0f, 2.6f, 1.6f}, -1.3f},
      {{1.7f, 1.3f, 0.8f}, 0.0f},
  }};
  drl::MapUpdate<Eigen::Vector3f> u;
  for (const auto& [origin, yaw] : views) {
    const std::vector<Eigen::Vector3f> frame = roomFrame(origin, yaw);
    u.cloud = frame;  // a view of the frame
    u.sensor_origin = origin.cast<double>();
    updater.integrate(u);
    octomap::Pointcloud points;
    for (const Eigen::Vector3f& p : frame) points.push_back(p.x(), p.y(), p.z());
    tree.insertPointCloud(points, octomap::point3d(origin.x(), origin.y(), origin.z()),
                          model.max_range, false, true);
  }
  const drl::HashedOccupancyVoxels& voxels = updater.store();
  const drl::eval::OctoMapAgreement a = drl::eval::compareWithOctoMap(voxels, tree);
  INFO("drl knows " << a.drl_known << " voxels, OctoMap " << a.octomap_known << ", " << a.same
                    << " in the same state; OctoMap's occupied " << a.octomap_occupied << ", "
                    << a.occupied_in_drl << " occupied in drl");
  CHECK(a.octomap_occupied > 1000);
  CHECK(a.either() > 20000);
  CHECK(static_cast<double>(a.same) >= 0.99 * static_cast<double>(a.either()));
  CHECK(static_cast<double>(a.occupied_in_drl) >= 0.99 * static_cast<double>(a.octomap_occupied));
  CHECK(updater.voxelsAdded() > 0);

  // The same frames through update() with a map to keep in step: the voxels are those of
  // integrate(), and the occupied ones the map did not hold became map points.
  drl::SpatialMap<drl::VoxelHash3> map;
  map.points.emplace_back(50.0f, 50.0f, 50.0f);
  map.normals.emplace_back(0.0f, 0.0f, 1.0f);
  map.search.resolution = 0.04f;
  map.build(0.2f);
  drl::OccupancyVoxelUpdater<drl::HashedOccupancyVoxels> with_map(drl::HashedOccupancyVoxels(model),
                                                                  model);
  for (const auto& [origin, yaw] : views) {
    const std::vector<Eigen::Vector3f> frame = roomFrame(origin, yaw);
    u.cloud = frame;  // a view of the frame
    u.sensor_origin = origin.cast<double>();
    with_map.update(map, u);
  }
  std::size_t differ = 0;
  voxels.forEach([&](const drl::VoxelKey& k, float) {
    differ += with_map.store().state(k) != voxels.state(k);
  });
  CHECK(differ == 0);
  CHECK(with_map.pointsAdded() > 1000);
}
#endif

namespace {

// A .bt file by hand: `levels` inner nodes down child 0 of each level, then a node whose child
// 0 is an occupied leaf. 15 levels put the leaf at OctoMap's finest level (depth 16); 16 go
// one level deeper than OctoMap's keys reach.
std::string chainBinaryTree(int levels, std::size_t nodes_in_header) {
  std::string bytes = "# Octomap OcTree binary file\nid OcTree\nsize " +
                      std::to_string(nodes_in_header) + "\nres 0.1\ndata\n";
  for (int level = 0; level < levels; ++level) bytes += std::string{'\x03', '\x00'};  // 11
  bytes += std::string{'\x02', '\x00'};  // child 0: occupied leaf (OctoMap's "01": bit 1 set)
  return bytes;
}

std::string readBytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace

TEST_CASE("OctoMap files: the node stream is checked before OctoMap reads it") {
  // A single occupied voxel at the end of 16 levels: 16 inner nodes and the leaf.
  const std::string good = chainBinaryTree(15, 17);
  const drl::OctoMapFileHeader h = drl::checkOctoMapFile(good, "chain.bt");
  CHECK(h.binary);
  CHECK(h.nodes == 17u);
  CHECK(h.resolution == 0.1);
  CHECK_THROWS_WITH(drl::checkOctoMapFile(chainBinaryTree(16, 18), "deep.bt"),
                    Catch::Contains("deep.bt") && Catch::Contains("deeper than"));
  CHECK_THROWS_WITH(drl::checkOctoMapFile(chainBinaryTree(15, 18), "count.bt"),
                    Catch::Contains("says 18 nodes, the data holds 17"));
  CHECK_THROWS_WITH(drl::checkOctoMapFile(good + "x", "stray.bt"),
                    Catch::Contains("1 stray bytes"));
  // Every truncation is refused, in the header or inside the node stream.
  for (std::size_t n = 0; n < good.size(); ++n)
    CHECK_THROWS_WITH(drl::checkOctoMapFile(std::string_view(good).substr(0, n), "cut.bt"),
                      Catch::Contains("cut.bt"));
  // Header edits: {text, replaced by, the error says}.
  const std::vector<std::array<std::string, 3>> edits = {
      {"# Octomap", "# Octopus", "line 1: not an OctoMap file"},
      {"id OcTree", "id ColorOcTree", "ColorOcTree"},
      {"id OcTree\n", "", "no 'id' line"},
      {"res 0.1", "res 0", "line 4: res '0'"},
      {"res 0.1", "res nan", "res 'nan'"},
      {"size 17", "size -17", "size '-17' is not a node count"},
      {"size 17", "size 17k", "size '17k'"},
      {"size 17\n", "size 17\ncolour 1\n", "line 4: unknown header keyword 'colour'"},
      {"data\n", "dat\n", "unknown header keyword 'dat'"}};
  for (const auto& [from, to, message] : edits) {
    std::string bytes = good;
    bytes.replace(bytes.find(from), from.size(), to);
    CHECK_THROWS_WITH(drl::checkOctoMapFile(bytes, "edited.bt"),
                      Catch::Contains("edited.bt") && Catch::Contains(message));
  }
#ifdef DRL_HAVE_OCTOMAP
  // The hand-made file reads in OctoMap as the voxel drl says it is: key 0 on every axis,
  // centre (0 - 2^15 + 0.5) * 0.1 m.
  const std::filesystem::path dir = drl::test::scratchDir("octomap_files");
  std::ofstream(dir / "chain.bt", std::ios::binary) << good;
  const drl::OctoMapMap chain = drl::loadOctoMapFile(dir / "chain.bt");
  REQUIRE(chain.occupied.size() == 1u);
  CHECK(chain.occupied.points[0].isApprox(Eigen::Vector3f::Constant(-3276.75f)));
  CHECK(chain.free_voxels == 0u);
#endif
}

#ifdef DRL_HAVE_OCTOMAP
TEST_CASE("OctoMap files load as point maps voxel for voxel, and bad files are a clear error") {
  // Occupied voxels: a floor patch and a 2x2x2 block aligned to its parent (OctoMap prunes it
  // into one leaf one level up, which the loader expands again); free voxels above the floor.
  const drl::OccupancyModel model;
  drl::OctoMapOccupancyVoxels store(model);
  std::set<std::tuple<int, int, int>> occupied;
  for (int y = 0; y < 10; ++y)
    for (int x = -5; x < 5; ++x) {
      store.seedOccupied(drl::VoxelKey(x, y, 0));
      occupied.emplace(x, y, 0);
      for (int z = 1; z < 4; ++z) store.add(drl::VoxelKey(x, y, z), -1.0f);
    }
  for (int z = 4; z < 6; ++z)
    for (int y = 20; y < 22; ++y)
      for (int x = 20; x < 22; ++x) {
        store.seedOccupied(drl::VoxelKey(x, y, z));
        occupied.emplace(x, y, z);
      }
  bool pruned = false;
  for (auto it = store.tree().begin_leafs(); it != store.tree().end_leafs(); ++it)
    pruned |= it.getDepth() < store.tree().getTreeDepth();
  REQUIRE(pruned);
  const std::filesystem::path dir = drl::test::scratchDir("octomap_maps");
  for (const char* name : {"map.bt", "map.ot"}) {
    INFO(name);
    store.save(dir / name);
    const drl::OctoMapMap map = drl::loadOctoMapFile(dir / name, model.occupied_threshold);
    CHECK(map.resolution == model.resolution);
    CHECK(map.free_voxels == 300u);
    std::set<std::tuple<int, int, int>> loaded;
    for (const Eigen::Vector3f& p : map.occupied.points) {
      const Eigen::Vector3f k = p / static_cast<float>(model.resolution);
      loaded.emplace(static_cast<int>(std::floor(k.x())), static_cast<int>(std::floor(k.y())),
                     static_cast<int>(std::floor(k.z())));
      // a voxel centre, not a corner
      CHECK((k - k.array().floor().matrix() - Eigen::Vector3f::Constant(0.5f)).norm() < 1e-3f);
    }
    CHECK(map.occupied.size() == occupied.size());
    CHECK(loaded == occupied);
  }
  // Every truncation of the saved files is refused, naming the file: OctoMap itself reads a
  // truncated .ot as a smaller tree without an error.
  for (const char* name : {"map.bt", "map.ot"}) {
    const std::string bytes = readBytes(dir / name);
    const std::filesystem::path cut = dir / (std::string("cut") + name);
    std::size_t refused = 0, tried = 0;
    for (std::size_t n = 0; n < bytes.size(); n += 7) {
      std::ofstream(cut, std::ios::binary) << bytes.substr(0, n);
      ++tried;
      try {
        (void)drl::loadOctoMapFile(cut);
      } catch (const drl::Error& e) {
        refused += std::string(e.what()).find(cut.string()) != std::string::npos;
      }
    }
    CHECK(refused == tried);
  }
  // A log-odds that is not a number in a .ot file; a .bt file named .ot; no occupied voxel;
  // a missing file, a directory, another extension.
  std::string ot = readBytes(dir / "map.ot");
  const drl::OctoMapFileHeader header = drl::checkOctoMapFile(ot, "map.ot");
  const float nan = NAN;
  ot.replace(header.data_offset, sizeof nan, reinterpret_cast<const char*>(&nan), sizeof nan);
  std::ofstream(dir / "nan.ot", std::ios::binary) << ot;
  CHECK_THROWS_WITH(drl::loadOctoMapFile(dir / "nan.ot"), Catch::Contains("non-finite log-odds"));
  std::filesystem::copy_file(dir / "map.bt", dir / "renamed.ot");
  CHECK_THROWS_WITH(drl::loadOctoMapFile(dir / "renamed.ot"),
                    Catch::Contains("a binary tree in a file named .ot"));
  drl::OctoMapOccupancyVoxels free_only(model);
  free_only.add(drl::VoxelKey(1, 2, 3), -1.0f);
  free_only.save(dir / "free.bt");
  CHECK_THROWS_WITH(drl::loadOctoMapFile(dir / "free.bt"), Catch::Contains("no occupied voxel"));
  CHECK_THROWS_WITH(drl::loadOctoMapFile(dir / "absent.bt"), Catch::Contains("no such file"));
  std::filesystem::create_directories(dir / "folder.bt");
  CHECK_THROWS_WITH(drl::loadOctoMapFile(dir / "folder.bt"), Catch::Contains("not a regular file"));
  std::filesystem::copy_file(dir / "map.bt", dir / "map.pcd");
  CHECK_THROWS_WITH(drl::loadOctoMapFile(dir / "map.pcd"), Catch::Contains("end in .bt or .ot"));
  // The bound on expanded voxels (a few bytes of pruned leaves can describe a solid
  // kilometre) is an error, not a partial map.
  CHECK_THROWS_WITH(drl::loadOctoMapFile(dir / "map.bt", 0.5, 50),
                    Catch::Contains("more than 50 occupied voxels"));
}
#endif

}  // namespace test_map_update_3d
