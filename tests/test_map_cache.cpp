// The prepared-map cache (drl/pipeline/map_cache.hpp over drl/io/cache_file.hpp): a map loaded
// from its cache is the map built, bit for bit; a cache of another map or other parameters is
// rebuilt, a damaged one is detected (and rebuilt) without trusting any of it, and a cache that
// cannot be written leaves a working map and says so. Also drl_localize with --map-cache.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cstdio>
#include <cstring>
#include <drl/io/cache_file.hpp>
#include <drl/io/map_server_writer.hpp>
#include <drl/pipeline/map_cache.hpp>
#include <drl/pipeline/planar_localizer.hpp>
#include <drl/pipeline/spatial_localizer.hpp>
#include <drl/sim/synthetic_map.hpp>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "circling_room_program.hpp"
#include "test_support.hpp"

namespace test_map_cache {

namespace {

using drl::MapCacheReport;
using drl::MapCacheStatus;

drl::PlanarMap<drl::LookupGrid2> planarMap(const drl::OccupancyGrid& grid,
                                           const drl::PlanarPipelineConfig& cfg,
                                           MapCacheReport& report) {
  return drl::makePlanarMap<drl::LookupGrid2>(grid, cfg, &report);
}

/// The same map: points, normals, the grid's geometry and every cell.
void requireSamePlanarMap(const drl::PlanarMap<drl::LookupGrid2>& a,
                          const drl::PlanarMap<drl::LookupGrid2>& b) {
  REQUIRE(a.points.size() == b.points.size());
  CHECK(a.points == b.points);
  CHECK(a.normals == b.normals);
  const auto ga = a.search.geometry(), gb = b.search.geometry();
  CHECK(ga.resolution == gb.resolution);
  CHECK(ga.max_distance == gb.max_distance);
  CHECK(ga.origin_x == gb.origin_x);
  CHECK(ga.origin_y == gb.origin_y);
  CHECK(ga.width == gb.width);
  CHECK(ga.height == gb.height);
  CHECK(a.search.cells() == b.search.cells());
  CHECK(a.search.points() == b.search.points());
}

std::vector<char> readBytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
void writeBytes(const std::filesystem::path& p, const std::vector<char>& bytes) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

/// A closed box of walls, floor and ceiling sampled every `step` m, with outward normals.
drl::PointCloud boxRoom(float step) {
  drl::PointCloud c;
  const Eigen::Vector3f size(3.0f, 2.5f, 2.0f);
  for (int axis = 0; axis < 3; ++axis) {
    const int u = (axis + 1) % 3, v = (axis + 2) % 3;
    for (int side = 0; side < 2; ++side) {
      for (float a = 0.0f; a <= size[u]; a += step) {
        for (float b = 0.0f; b <= size[v]; b += step) {
          Eigen::Vector3f p;
          p[axis] = side * size[axis];
          p[u] = a;
          p[v] = b;
          Eigen::Vector3f n = Eigen::Vector3f::Zero();
          n[axis] = side ? 1.0f : -1.0f;
          c.points.push_back(p);
          c.normals.push_back(n);
        }
      }
    }
  }
  return c;
}

}  // namespace

TEST_CASE("cache hash: the digest depends on the bytes only, not on how they were split") {
  std::mt19937 rng(7);
  std::vector<unsigned char> bytes(1000);
  for (auto& b : bytes) b = static_cast<unsigned char>(rng());
  drl::CacheHash whole;
  whole.bytes(bytes.data(), bytes.size());
  for (int trial = 0; trial < 20; ++trial) {
    drl::CacheHash pieces;
    std::size_t at = 0;
    while (at < bytes.size()) {
      const std::size_t n = std::min<std::size_t>(bytes.size() - at, rng() % 23);
      pieces.bytes(bytes.data() + at, n);
      at += n;
    }
    CHECK(pieces.digest() == whole.digest());
  }
  drl::CacheHash other;
  bytes[500] ^= 1;
  other.bytes(bytes.data(), bytes.size());
  CHECK(other.digest() != whole.digest());
  // A trailing zero byte is not the same content.
  drl::CacheHash longer;
  bytes[500] ^= 1;
  bytes.push_back(0);
  longer.bytes(bytes.data(), bytes.size());
  CHECK(longer.digest() != whole.digest());
}

TEST_CASE("cache file: sections read back as written, damage, other keys and lies refused") {
  const auto dir = drl::test::scratchDir("map_cache_file");
  const auto path = dir / "sections.drlcache";
  const std::vector<std::int32_t> cells{1, -1, 7, 3};
  const std::vector<Eigen::Vector2f> points{{1.0f, 2.0f}, {3.0f, 4.5f}};
  {
    drl::CacheWriter w("test kind", 42);
    w.value(2.5f);
    w.array(cells);
    w.array(points);
    w.write(path);
  }
  {
    drl::CacheReader r;
    REQUIRE(r.open(path, "test kind", 42) == drl::CacheRead::Ok);
    float v = 0.0f;
    std::vector<std::int32_t> c;
    std::vector<Eigen::Vector2f> p;
    REQUIRE(r.value(v));
    REQUIRE(r.array(c));
    REQUIRE(r.array(p));
    REQUIRE(r.finish());
    CHECK(v == 2.5f);
    CHECK(c == cells);
    CHECK(p == points);
  }
  drl::CacheReader other_key, other_kind, missing;
  CHECK(other_key.open(path, "test kind", 43) == drl::CacheRead::Stale);
  CHECK(other_kind.open(path, "other kind", 42) == drl::CacheRead::Stale);
  CHECK(missing.open(dir / "none.drlcache", "test kind", 42) == drl::CacheRead::Missing);

  const std::vector<char> good = readBytes(path);
  SECTION("a flipped payload byte fails the checksum") {
    std::vector<char> bad = good;
    bad[bad.size() - 3] ^= 0x10;
    writeBytes(path, bad);
    drl::CacheReader r;
    REQUIRE(r.open(path, "test kind", 42) == drl::CacheRead::Ok);
    float v;
    std::vector<std::int32_t> c;
    std::vector<Eigen::Vector2f> p;
    CHECK((r.value(v) && r.array(c) && r.array(p) && r.finish()) == false);
    CHECK(r.why() == "checksum mismatch");
  }
  SECTION("a truncated file is corrupt before any section is read") {
    writeBytes(path, std::vector<char>(good.begin(), good.end() - 5));
    drl::CacheReader r;
    CHECK(r.open(path, "test kind", 42) == drl::CacheRead::Corrupt);
  }
  SECTION("a section claiming more elements than the file holds allocates nothing") {
    std::vector<char> bad = good;
    // The second section's count (after the header, the float's section and its 4 bytes).
    const std::size_t count_at = 72 + 16 + 4;
    const std::uint64_t huge = std::uint64_t{1} << 40;
    std::memcpy(bad.data() + count_at, &huge, sizeof huge);
    writeBytes(path, bad);
    drl::CacheReader r;
    REQUIRE(r.open(path, "test kind", 42) == drl::CacheRead::Ok);
    float v;
    std::vector<std::int32_t> c;
    REQUIRE(r.value(v));
    CHECK_FALSE(r.array(c));
    CHECK(c.empty());
    CHECK(r.why().find("more than the file holds") != std::string::npos);
  }
  SECTION("a section of another element type is refused") {
    drl::CacheReader r;
    REQUIRE(r.open(path, "test kind", 42) == drl::CacheRead::Ok);
    double wrong;
    CHECK_FALSE(r.value(wrong));
  }
  SECTION("garbage is not a cache") {
    writeBytes(path, std::vector<char>(200, 'x'));
    drl::CacheReader r;
    CHECK(r.open(path, "test kind", 42) == drl::CacheRead::Corrupt);
    CHECK(r.why().find("bad magic") != std::string::npos);
  }
}

TEST_CASE("planar map cache: created, then loaded as the same map, stale and corrupt rebuilt") {
  const drl::OccupancyGrid grid = drl::sim::makeSyntheticRoom(0.05);
  drl::PlanarPipelineConfig cfg;
  // A lookup grid as coarse as the map (instead of 1 cm): each section builds it three or four
  // times, 25 times fewer cells keeps that cheap under the sanitizers.
  cfg.map.lookup_resolution = 0.05f;
  const auto dir = drl::test::scratchDir("map_cache_planar");
  const std::string path = (dir / "room.drlcache").string();
  std::filesystem::remove(path);
  cfg.map.cache = path;

  drl::PlanarPipelineConfig memory_only = cfg;
  memory_only.map.cache = "none";
  MapCacheReport report;
  const auto built = planarMap(grid, memory_only, report);
  CHECK(report.status == MapCacheStatus::MemoryOnly);
  CHECK_FALSE(std::filesystem::exists(path));

  const auto created = planarMap(grid, cfg, report);
  CHECK(report.status == MapCacheStatus::Created);
  REQUIRE(std::filesystem::exists(path));
  requireSamePlanarMap(created, built);

  const auto loaded = planarMap(grid, cfg, report);
  CHECK(report.status == MapCacheStatus::Loaded);
  requireSamePlanarMap(loaded, built);
  // The loaded grid answers queries as the built one, and is a structure of its own.
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> x(-1.0f, 13.0f), y(-1.0f, 6.0f);
  for (int k = 0; k < 2000; ++k) {
    const Eigen::Vector2f q(x(rng), y(rng));
    const drl::Nearest a = loaded.search.nearest(q), b = built.search.nearest(q);
    REQUIRE(a.found() == b.found());
    if (a.found()) CHECK(a.index == b.index);
  }
  CHECK(loaded.search.revision() != built.search.revision());

  SECTION("another parameter makes the cache stale") {
    drl::PlanarPipelineConfig finer = cfg;
    finer.map.lookup_resolution = 0.04f;
    const auto rebuilt = planarMap(grid, finer, report);
    CHECK(report.status == MapCacheStatus::RebuiltStale);
    CHECK(rebuilt.search.geometry().resolution == 0.04f);
    planarMap(grid, finer, report);
    CHECK(report.status == MapCacheStatus::Loaded);
  }
  SECTION("one changed cell makes the cache stale") {
    drl::OccupancyGrid moved = grid;
    const auto free_cell =
        std::find(moved.cells.begin(), moved.cells.end(), drl::OccupancyGrid::kFree);
    REQUIRE(free_cell != moved.cells.end());
    *free_cell = drl::OccupancyGrid::kOccupied;
    const auto rebuilt = planarMap(moved, cfg, report);
    CHECK(report.status == MapCacheStatus::RebuiltStale);
    CHECK(rebuilt.points.size() == built.points.size() + 1);
  }
  SECTION("a damaged cache is rebuilt, with the reason") {
    std::vector<char> bytes = readBytes(path);
    bytes[bytes.size() / 2] ^= 0x01;
    writeBytes(path, bytes);
    const auto rebuilt = planarMap(grid, cfg, report);
    CHECK(report.status == MapCacheStatus::RebuiltCorrupt);
    CHECK(report.reason == "checksum mismatch");
    requireSamePlanarMap(rebuilt, built);
    planarMap(grid, cfg, report);
    CHECK(report.status == MapCacheStatus::Loaded);  // it was rewritten
  }
  SECTION("a cache with the right key and checksum but cells naming no map point is refused") {
    // What a bug in another writer could produce: the structure check, not the checksum,
    // catches it.
    std::vector<std::int32_t> cells = built.search.cells();
    cells[cells.size() / 3] = static_cast<std::int32_t>(built.points.size());
    const float reach = built.search.maxDistance();
    drl::CacheWriter w(
        drl::map_cache_detail::kPlanarLookupGridKind,
        drl::planarMapCacheKey(grid, cfg.map.normal_radius, cfg.map.lookup_resolution, reach));
    w.array(built.points);
    w.array(built.normals);
    w.value(built.search.geometry());
    w.array(cells);
    w.write(path);
    const auto rebuilt = planarMap(grid, cfg, report);
    CHECK(report.status == MapCacheStatus::RebuiltCorrupt);
    CHECK(report.reason.find("names map point") != std::string::npos);
    requireSamePlanarMap(rebuilt, built);
  }
  SECTION("a cache that cannot be written leaves a working map and says why") {
    drl::PlanarPipelineConfig nowhere = cfg;
    nowhere.map.cache = (dir / "no such directory" / "room.drlcache").string();
    const auto map = planarMap(grid, nowhere, report);
    CHECK(report.status == MapCacheStatus::WriteFailed);
    CHECK(report.reason.find("cannot create") != std::string::npos);
    requireSamePlanarMap(map, built);
  }
}

TEST_CASE("spatial map cache: the voxel hash loaded is the one built") {
  const drl::PointCloud room = boxRoom(0.05f);
  drl::SpatialPipelineConfig cfg;
  cfg.map.search_resolution = 0.05f;
  const auto dir = drl::test::scratchDir("map_cache_spatial");
  const std::string path = (dir / "box.drlcache").string();
  std::filesystem::remove(path);
  MapCacheReport report;
  const auto built =
      drl::makeSpatialMap<drl::VoxelHash3>(room, cfg, Eigen::Vector3d::Zero(), &report);
  CHECK(report.status == MapCacheStatus::MemoryOnly);
  cfg.map.cache = path;
  drl::makeSpatialMap<drl::VoxelHash3>(room, cfg, Eigen::Vector3d::Zero(), &report);
  CHECK(report.status == MapCacheStatus::Created);
  const auto loaded =
      drl::makeSpatialMap<drl::VoxelHash3>(room, cfg, Eigen::Vector3d::Zero(), &report);
  CHECK(report.status == MapCacheStatus::Loaded);
  CHECK(loaded.points == built.points);
  CHECK(loaded.normals == built.normals);
  CHECK(loaded.search.cells() == built.search.cells());
  CHECK(loaded.search.blockCoordinates() == built.search.blockCoordinates());
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-0.3f, 3.3f);
  for (int k = 0; k < 2000; ++k) {
    const Eigen::Vector3f q(u(rng), u(rng), u(rng));
    const drl::Nearest a = loaded.search.nearest(q), b = built.search.nearest(q);
    REQUIRE(a.found() == b.found());
    if (a.found()) CHECK(a.index == b.index);
  }
  // Another map origin is another map.
  drl::makeSpatialMap<drl::VoxelHash3>(room, cfg, Eigen::Vector3d(0.0, 0.0, 1.0), &report);
  CHECK(report.status == MapCacheStatus::RebuiltStale);
}

TEST_CASE("drl_localize --map-cache: written at the first run, loaded at the next, same poses") {
  const drl::test::CirclingRoomRun room = drl::test::circlingRoomRun("map_cache_program");
  const std::filesystem::path map = room.dir / "map.yaml";
  drl::writeOccupancyGrid(room.world, map.string());
  const std::filesystem::path cache = room.dir / "room.drlcache";
  std::filesystem::remove(cache);
  std::filesystem::remove(map.string() + ".drlcache");
  const auto run = [&](const std::string& cache_option, const std::string& trajectory) {
    return room.localize("--map '" + map.string() + "' --initial-pose '" + room.start_pose + "' " +
                         cache_option + " --trajectory '" + (room.dir / trajectory).string() + "'");
  };
  REQUIRE(run("--map-cache none", "none.tum") == 0);
  CHECK_FALSE(std::filesystem::exists(cache));
  CHECK_FALSE(std::filesystem::exists(map.string() + ".drlcache"));
  REQUIRE(run("--map-cache '" + cache.string() + "'", "created.tum") == 0);
  REQUIRE(std::filesystem::exists(cache));
  REQUIRE(run("--map-cache '" + cache.string() + "'", "loaded.tum") == 0);
  std::ifstream out(room.dir / "out.txt");
  std::stringstream summary;
  summary << out.rdbuf();
  CHECK(summary.str().find("map cache: loaded") != std::string::npos);
  const std::vector<char> reference = readBytes(room.dir / "none.tum");
  CHECK(reference.size() > 100);
  CHECK(readBytes(room.dir / "created.tum") == reference);
  CHECK(readBytes(room.dir / "loaded.tum") == reference);
  // Without the option the cache goes next to the map.
  REQUIRE(run("", "default.tum") == 0);
  CHECK(std::filesystem::exists(map.string() + ".drlcache"));
}

}  // namespace test_map_cache
