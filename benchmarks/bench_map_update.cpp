// Cost of one map update at maps of 10^4, 10^5 and 10^6 points (paper section 2.6; the cost
// must not grow with the map): the 3 DoF occupancy updater on a building of square rooms,
// and 6 DoF point integration into a voxel-hash map, each against rebuilding the map's search
// structure whole after the update, which is what DRL does per update (its kd-tree rebuild);
// the 6 DoF occupancy voxel updater with drl's hashed voxels and with OctoMap's OcTree as the
// store, against plain OctoMap's insertPointCloud on the same clouds.
// Synthetic maps made here; each iteration alternates scans so that every update changes
// the map (an object appears, then is gone again).
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>
#include <vector>

#include "drl/mapping/occupancy_grid_updater.hpp"
#include "drl/mapping/occupancy_voxel_updater.hpp"
#include "drl/mapping/occupancy_voxels.hpp"
#include "drl/mapping/point_integration.hpp"
#include "drl/search/lookup_grid.hpp"
#include "drl/search/planar_map.hpp"
#include "drl/search/reference_map.hpp"
#include "drl/search/voxel_hash.hpp"
#ifdef DRL_HAVE_OCTOMAP
#include <octomap/OcTree.h>

#include "drl/adapters/octomap_occupancy.hpp"
#include "drl/eval/octomap_agreement.hpp"
#endif

namespace {

constexpr double kRes = 0.05;    // m, grid cell
constexpr double kRoom = 5.0;    // m, side of a room
constexpr int kRoomCells = 100;  // kRoom / kRes

/// A building of rooms x rooms square rooms, walls one cell thick: about 400 occupied cells per
/// room.
drl::OccupancyGrid building(int rooms) {
  drl::OccupancyGrid g;
  g.resolution = kRes;
  g.width = g.height = rooms * kRoomCells + 1;
  g.cells.assign(static_cast<std::size_t>(g.width) * g.height, drl::OccupancyGrid::kFree);
  for (int j = 0; j < g.height; ++j)
    for (int i = 0; i < g.width; ++i)
      if (i % kRoomCells == 0 || j % kRoomCells == 0) g.at(i, j) = drl::OccupancyGrid::kOccupied;
  return g;
}

/// 500 returns of a 360-degree scan from the centre of room (0, 0), on its walls, and, when
/// `with_box`, on a 0.6 m box in front of the robot instead.
std::vector<Eigen::Vector2f> roomScan(bool with_box) {
  std::vector<Eigen::Vector2f> out;
  const double c = 0.5 * kRoom;
  for (int k = 0; k < 500; ++k) {
    const double a = 2.0 * M_PI * k / 500;
    const Eigen::Vector2d d(std::cos(a), std::sin(a));
    double r = 0.5 * kRoom / std::max(std::abs(d.x()), std::abs(d.y()));
    if (with_box && d.x() > 0.0 && std::abs(d.y() / d.x()) < 0.3 / 1.0) r = 1.0 / d.x();
    out.push_back((Eigen::Vector2d(c, c) + r * d).cast<float>());
  }
  return out;
}

int roomsFor(std::int64_t points) {
  return std::max(1, static_cast<int>(std::sqrt(points / 400.0)));
}

drl::PlanarMap<> planarMap(const drl::OccupancyGrid& g) {
  drl::LookupGrid2 search;
  search.resolution = static_cast<float>(kRes);
  return drl::PlanarMap<>::fromCloud(drl::planarMapFromGrid(g, 0.1), 0.5f, search);
}

/// The occupancy updates, and with `rebuild` the lookup grid rebuilt whole after each one
/// (the cost DRL pays per update, its kd-tree rebuild).
void occupancyUpdates(benchmark::State& state, bool rebuild) {
  const drl::OccupancyGrid g = building(roomsFor(state.range(0)));
  drl::PlanarMap<> map = planarMap(g);
  drl::OccupancyGridUpdater updater(g, drl::OccupancyModel{}, 0.1);
  const std::vector<Eigen::Vector2f> scans[2] = {roomScan(true), roomScan(false)};
  drl::MapUpdate<Eigen::Vector2f> u;
  u.sensor_origin = Eigen::Vector3d(0.5 * (kRoom + kRes), 0.5 * (kRoom + kRes), 0.0);
  std::size_t k = 0;
  for (auto _ : state) {
    u.cloud = scans[(k++ / 32) % 2];  // 32 scans with the box, 32 without: it comes, goes
    benchmark::DoNotOptimize(updater.update(map, u));
    if (rebuild) map.build(0.5f);
  }
  state.counters["map_points"] = static_cast<double>(map.points.size());
  state.counters["cells_added"] = static_cast<double>(updater.cellsAdded());
  state.counters["cells_cleared"] = static_cast<double>(updater.cellsCleared());
}
/// Maps of 10^4, 10^5 and 10^6 points: the cost of an update must not follow the map's size.
void mapSizes(benchmark::internal::Benchmark* b) {
  b->RangeMultiplier(10)->Range(10'000, 1'000'000);
}
void BM_OccupancyUpdate2D(benchmark::State& state) { occupancyUpdates(state, false); }
void BM_OccupancyUpdate2D_Rebuild(benchmark::State& state) { occupancyUpdates(state, true); }
BENCHMARK(BM_OccupancyUpdate2D)->Apply(mapSizes)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_OccupancyUpdate2D_Rebuild)->Apply(mapSizes)->Unit(benchmark::kMicrosecond);

/// A floor of `points` surfels on a 5 cm lattice, normals up, in a voxel hash of 2 cm.
drl::ReferenceMap<3, drl::VoxelHash3> floorMap(std::int64_t points) {
  drl::ReferenceMap<3, drl::VoxelHash3> m;
  const int side = static_cast<int>(std::sqrt(static_cast<double>(points)));
  for (int j = 0; j < side; ++j)
    for (int i = 0; i < side; ++i) {
      m.points.emplace_back(0.05f * i, 0.05f * j, 0.0f);
      m.normals.emplace_back(0.0f, 0.0f, 1.0f);
    }
  m.search.resolution = 0.02f;
  m.build(0.1f);
  return m;
}

/// 30 000 registered points: 29 700 on the floor near the origin (inliers) and 300 on a box
/// face that moves a little each scan (outliers, new voxels), as when an object is brought in.
std::vector<Eigen::Vector3f> depthCloud(int scan) {
  std::mt19937 rng(static_cast<unsigned>(scan));
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<Eigen::Vector3f> out;
  for (int k = 0; k < 29'700; ++k) out.emplace_back(3.0f * u(rng), 3.0f * u(rng), 0.003f * u(rng));
  const float x = 1.0f + 0.02f * static_cast<float>(scan % 50);
  for (int k = 0; k < 300; ++k) out.emplace_back(x, 1.0f + 0.5f * u(rng), 0.2f + 0.5f * u(rng));
  return out;
}

/// The 16 clouds an update benchmark alternates, and their sensor origin.
std::vector<std::vector<Eigen::Vector3f>> depthClouds() {
  std::vector<std::vector<Eigen::Vector3f>> clouds;
  for (int s = 0; s < 16; ++s) clouds.push_back(depthCloud(s));
  return clouds;
}
const Eigen::Vector3d kDepthSensorOrigin(1.5, -1.0, 1.0);

/// One updater.update(map, cloud) per iteration over the alternating depth clouds; after()
/// follows each update (a rebuild, or nothing). The steady state is timed: one untimed pass
/// over the clouds first, whose first update (an updater's one-time indexing of the map it
/// is given, O(map)) is reported as first_update_ms.
template <class Updater, class Map, class After>
void updateEachIteration(benchmark::State& state, Updater& updater, Map& map, After after) {
  const auto clouds = depthClouds();
  drl::MapUpdate<Eigen::Vector3f> u;
  u.sensor_origin = kDepthSensorOrigin;
  for (std::size_t k = 0; k < clouds.size(); ++k) {
    const auto start = std::chrono::steady_clock::now();
    u.cloud = clouds[k];
    benchmark::DoNotOptimize(updater.update(map, u));
    after();
    if (k == 0)
      state.counters["first_update_ms"] =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
              .count();
  }
  std::size_t k = 0;
  for (auto _ : state) {
    u.cloud = clouds[k++ % clouds.size()];
    benchmark::DoNotOptimize(updater.update(map, u));
    after();
  }
  state.counters["map_points"] = static_cast<double>(map.points.size());
}

/// Point integration, and with `rebuild` the voxel hash rebuilt whole after each update
/// (DRL's per-update rebuild).
void pointIntegrations(benchmark::State& state, bool rebuild) {
  auto map = floorMap(state.range(0));
  drl::PointIntegration<3> updater;  // outliers only, 2 cm voxels: DRL's 3D SLAM setting
  updateEachIteration(state, updater, map, [&] {
    if (rebuild) map.build(0.1f);
  });
}
/// Point integration with merge_limit 100 (SLAM): each return near a map point is averaged
/// into it; a point moves (nudged, or re-inserted beyond half a voxel) once its mean has left
/// it by a twentieth of the voxel.
void BM_PointIntegration3D_Merge(benchmark::State& state) {
  auto map = floorMap(state.range(0));
  drl::PointIntegrationConfig c;
  c.merge_limit = 100;
  drl::PointIntegration<3> updater(c);
  updateEachIteration(state, updater, map, [] {});
  state.counters["moves_per_update"] =
      static_cast<double>(updater.pointsMoved()) / static_cast<double>(state.iterations() + 16);
}
BENCHMARK(BM_PointIntegration3D_Merge)->Apply(mapSizes)->Unit(benchmark::kMillisecond);
void BM_PointIntegration3D(benchmark::State& state) { pointIntegrations(state, false); }
void BM_PointIntegration3D_Rebuild(benchmark::State& state) { pointIntegrations(state, true); }
BENCHMARK(BM_PointIntegration3D)->Apply(mapSizes)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PointIntegration3D_Rebuild)->Apply(mapSizes)->Unit(benchmark::kMillisecond);

/// 6 DoF occupancy: the 3 DoF occupancy updater's 3D counterpart on 5 cm voxels with a 5 m
/// range, on the same 30 000-point clouds and floor maps as the point integration.
drl::OccupancyModel occupancyModel3D() {
  drl::OccupancyModel m;
  m.max_range = 5.0;
  return m;
}

/// A map with one far point: nothing for the updater to keep in step or snap returns to, as
/// for plain OctoMap (a SLAM run's start).
drl::ReferenceMap<3, drl::VoxelHash3> nothingMap() {
  drl::ReferenceMap<3, drl::VoxelHash3> nothing;
  nothing.points.emplace_back(1.0e3f, 1.0e3f, 1.0e3f);
  nothing.normals.emplace_back(0.0f, 0.0f, 1.0f);
  nothing.search.resolution = 0.02f;
  nothing.build(0.1f);
  return nothing;
}

template <class Store>
void occupancyVoxelUpdates(benchmark::State& state, Store store,
                           drl::OccupancyModel model = occupancyModel3D()) {
  auto map = state.range(0) > 0 ? floorMap(state.range(0)) : nothingMap();
  drl::OccupancyVoxelUpdater<Store> updater(std::move(store), model);
  updateEachIteration(state, updater, map, [] {});
  state.counters["voxels"] = static_cast<double>(updater.store().size());
  state.counters["points_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * 30'000.0, benchmark::Counter::kIsRate);
}
void BM_OccupancyVoxels3D_Hashed(benchmark::State& state) {
  occupancyVoxelUpdates(state, drl::HashedOccupancyVoxels(occupancyModel3D()));
}
BENCHMARK(BM_OccupancyVoxels3D_Hashed)->Apply(mapSizes)->Unit(benchmark::kMillisecond);

/// The same store with ray_rules octomap (OcTree::insertPointCloud's map), with no map (0), as
/// plain OctoMap below, and on the floor maps.
void BM_OccupancyVoxels3D_Hashed_OctoMapRules(benchmark::State& state) {
  drl::OccupancyModel m = occupancyModel3D();
  m.ray_rules = drl::RayRules::OctoMap;
  occupancyVoxelUpdates(state, drl::HashedOccupancyVoxels(m), m);
}
BENCHMARK(BM_OccupancyVoxels3D_Hashed_OctoMapRules)
    ->Arg(0)
    ->Apply(mapSizes)
    ->Unit(benchmark::kMillisecond);

/// The voxel map on its own (OccupancyVoxelUpdater::integrate: no localization map to keep in
/// step), the same clouds: what plain OctoMap's insertPointCloud below does.
template <class Store>
void voxelIntegrations(benchmark::State& state, drl::RayRules rules) {
  drl::OccupancyModel m = occupancyModel3D();
  m.ray_rules = rules;
  drl::OccupancyVoxelUpdater<Store> updater(Store(m), m);
  const auto clouds = depthClouds();
  drl::MapUpdate<Eigen::Vector3f> u;
  u.sensor_origin = kDepthSensorOrigin;
  std::size_t k = 0;
  for (auto _ : state) {
    u.cloud = clouds[k++ % clouds.size()];
    benchmark::DoNotOptimize(updater.integrate(u));
  }
  state.counters["voxels"] = static_cast<double>(updater.store().size());
  state.counters["points_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * 30'000.0, benchmark::Counter::kIsRate);
}
/// Both ray rules (0: drl's, 1: OctoMap's insertPointCloud), timed in ms.
void eachRayRule(benchmark::internal::Benchmark* b) {
  b->ArgName("octomap_rules")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
}
void BM_VoxelIntegrate_Hashed(benchmark::State& state) {
  voxelIntegrations<drl::HashedOccupancyVoxels>(state, static_cast<drl::RayRules>(state.range(0)));
}
BENCHMARK(BM_VoxelIntegrate_Hashed)->Apply(eachRayRule);

#ifdef DRL_HAVE_OCTOMAP
void BM_VoxelIntegrate_OctoMap(benchmark::State& state) {
  voxelIntegrations<drl::OctoMapOccupancyVoxels>(state, static_cast<drl::RayRules>(state.range(0)));
}
BENCHMARK(BM_VoxelIntegrate_OctoMap)->Apply(eachRayRule);

void BM_OccupancyVoxels3D_OctoMap(benchmark::State& state) {
  occupancyVoxelUpdates(state, drl::OctoMapOccupancyVoxels(occupancyModel3D()));
}
BENCHMARK(BM_OccupancyVoxels3D_OctoMap)->Apply(mapSizes)->Unit(benchmark::kMillisecond);

/// Plain OctoMap on the same clouds: OcTree::insertPointCloud (which has no map to keep in
/// step), without and with discretize (one ray per end voxel), with the same sensor model.
void BM_OctoMapInsertPointCloud(benchmark::State& state) {
  const drl::OccupancyModel m = occupancyModel3D();
  octomap::OcTree tree(m.resolution);
  drl::configureOcTree(tree, m);
  std::vector<octomap::Pointcloud> clouds(16);
  for (int s = 0; s < 16; ++s)
    for (const Eigen::Vector3f& p : depthCloud(s)) clouds[s].push_back(p.x(), p.y(), p.z());
  const Eigen::Vector3f o = kDepthSensorOrigin.cast<float>();
  const octomap::point3d origin(o.x(), o.y(), o.z());
  const bool discretize = state.range(0) != 0;
  std::size_t k = 0;
  for (auto _ : state)
    tree.insertPointCloud(clouds[k++ % clouds.size()], origin, m.max_range, false, discretize);
  state.counters["voxels"] = static_cast<double>(tree.getNumLeafNodes());
  state.counters["points_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * 30'000.0, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_OctoMapInsertPointCloud)
    ->ArgName("discretize")
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond);

/// Whether drl's hashed voxels hold what plain OctoMap holds after the same 16 clouds: both
/// start from nothing (no map, as in SLAM), the same sensor model; OcTree::insertPointCloud
/// with discretize. Printed before the benchmarks, as bench_planar prints its pose agreement.
/// drl's rays clear only voxels they pass within clear_width of the centre, and its returns
/// near a map point score that point's voxel: where OctoMap marks a ray's edge voxel free,
/// drl may leave it unknown (docs/map_update.md).
void printOctoMapAgreement(drl::RayRules rules) {
  drl::OccupancyModel m = occupancyModel3D();
  m.ray_rules = rules;
  auto nothing = nothingMap();
  drl::OccupancyVoxelUpdater<drl::HashedOccupancyVoxels> updater(drl::HashedOccupancyVoxels(m), m);
  octomap::OcTree tree(m.resolution);
  drl::configureOcTree(tree, m);
  drl::MapUpdate<Eigen::Vector3f> u;
  u.sensor_origin = kDepthSensorOrigin;
  const Eigen::Vector3f o = kDepthSensorOrigin.cast<float>();
  for (const auto& cloud : depthClouds()) {
    u.cloud = cloud;
    updater.update(nothing, u);
    octomap::Pointcloud points;
    for (const Eigen::Vector3f& p : cloud) points.push_back(p.x(), p.y(), p.z());
    tree.insertPointCloud(points, octomap::point3d(o.x(), o.y(), o.z()), m.max_range, false, true);
  }
  const drl::eval::OctoMapAgreement a = drl::eval::compareWithOctoMap(updater.store(), tree);
  const auto percent = [](std::size_t part, std::size_t whole) {
    return whole ? 100.0 * part / whole : 0.0;
  };
  std::printf(
      "voxel states after the 16 clouds, drl's hashed voxels (ray_rules %s) vs "
      "OcTree::insertPointCloud (discretize), no map:\n  drl knows %zu voxels, OctoMap %zu; of "
      "drl's %.2f %% in "
      "OctoMap's state; of OctoMap's %zu occupied %.2f %% occupied in drl; of the %zu "
      "either knows %.2f %% in the same state\n",
      drl::enumName(rules, drl::kRayRulesNames, "?"), a.drl_known, a.octomap_known,
      percent(a.same, a.drl_known), a.octomap_occupied,
      percent(a.occupied_in_drl, a.octomap_occupied), a.either(), percent(a.same, a.either()));
}
#endif

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
#ifdef DRL_HAVE_OCTOMAP
  printOctoMapAgreement(drl::RayRules::Drl);
  printOctoMapAgreement(drl::RayRules::OctoMap);
#endif
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
