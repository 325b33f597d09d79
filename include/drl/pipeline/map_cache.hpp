#pragma once
// The prepared map (points, normals and the search structure over them: LookupGrid2 in 3 DoF,
// VoxelHash3 in 6 DoF) kept in a cache file next to the map, so that a restart loads in
// milliseconds what took a brushfire over the whole grid or a kd-tree query per voxel to build
// (issue 12: 84 ms for the Jarvis grid, 1.2 s for the ASL arena cloud on this machine).
//
// The cache is keyed by the map's content (every cell, or every point and normal, as given)
// and by every parameter that changes the preparation, plus a version string per structure
// that is bumped whenever its build algorithm changes. A cache of another map or other
// parameters is rebuilt and rewritten; a damaged one (size, checksum or indices that do not
// add up) too, with the reason in the report. A cache that cannot be written is reported and
// the map used from memory: the cache only saves time.

#include <array>
#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "drl/core/enum_names.hpp"
#include "drl/core/error.hpp"
#include "drl/core/occupancy_grid.hpp"
#include "drl/io/cache_file.hpp"
#include "drl/search/lookup_grid.hpp"
#include "drl/search/reference_map.hpp"
#include "drl/search/voxel_hash.hpp"

namespace drl {

/// What preparing a map did with its cache.
enum class MapCacheStatus {
  MemoryOnly,      // no cache file configured
  Loaded,          // read from the cache file
  Created,         // no cache file yet: built and written
  RebuiltStale,    // a cache of another map, other parameters or an older drl: rebuilt, rewritten
  RebuiltCorrupt,  // a damaged cache: rebuilt and rewritten
  WriteFailed,     // built, but the cache could not be written (the map is used from memory)
};
inline constexpr EnumName<MapCacheStatus> kMapCacheStatusNames[] = {
    {MapCacheStatus::MemoryOnly, "memory only"},
    {MapCacheStatus::Loaded, "loaded"},
    {MapCacheStatus::Created, "created"},
    {MapCacheStatus::RebuiltStale, "rebuilt (stale)"},
    {MapCacheStatus::RebuiltCorrupt, "rebuilt (corrupt)"},
    {MapCacheStatus::WriteFailed, "write failed"},
};
inline const char* toString(MapCacheStatus s) {
  return enumName(s, kMapCacheStatusNames, "unknown");
}

struct MapCacheReport {
  MapCacheStatus status = MapCacheStatus::MemoryOnly;
  std::string path;
  std::string reason;  // why it was rebuilt or could not be written; empty otherwise
};

/// The cache file a program uses for map file `map_file` under the parameter-file setting
/// `setting` (map.cache): "none" = no cache (""), "" = next to the map (MAP.yaml ->
/// MAP.yaml.drlcache; nothing without a map file), anything else = that path.
inline std::string mapCachePath(const std::string& setting, const std::string& map_file) {
  if (setting == "none") return "";
  if (!setting.empty()) return setting;
  return map_file.empty() ? std::string() : map_file + ".drlcache";
}

/// The cache file the library uses for map.cache `setting`: only a path caches ("" and
/// "none" keep the map in memory; the programs resolve "" with mapCachePath first).
inline std::string mapCacheFile(const std::string& setting) {
  return setting == "none" ? std::string() : setting;
}

namespace map_cache_detail {

// Bump the version in a kind whenever the structure's build algorithm or layout changes: a
// cache written by the old code is then stale, never silently used.
inline constexpr std::string_view kPlanarLookupGridKind = "drl planar map lookup grid v1";
inline constexpr std::string_view kSpatialVoxelHashKind = "drl spatial map voxel hash v1";

inline void writeSearch(CacheWriter& w, const LookupGrid2& s) {
  w.value(s.geometry());
  w.array(s.cells());
}

inline void writeSearch(CacheWriter& w, const VoxelHash3& s) {
  w.value(s.geometry());
  w.ownedArray(s.blockCoordinates());
  w.array(s.cells());
}

/// The map from the cache at `path` when it is the one for `key`; the read's outcome and reason
/// otherwise (`map` then untouched).
template <int Dim, class Search>
CacheRead readMap(const std::string& path, std::string_view kind, std::uint64_t key,
                  ReferenceMap<Dim, Search>& map, std::string& why) {
  CacheReader r;
  const CacheRead opened = r.open(path, kind, key);
  if (opened != CacheRead::Ok) {
    why = r.why();
    return opened;
  }
  ReferenceMap<Dim, Search> loaded;
  typename Search::Geometry geometry;
  std::vector<std::int32_t> cells;
  bool ok = r.array(loaded.points) && r.array(loaded.normals) && r.value(geometry);
  if constexpr (std::is_same_v<Search, VoxelHash3>) {
    std::vector<VoxelHash3::BlockCoordinates> blocks;
    ok = ok && r.array(blocks) && r.array(cells) && r.finish();
    if (ok) {
      try {
        loaded.search.restore(loaded.points, geometry, blocks, std::move(cells));
      } catch (const Error& e) {
        why = e.what();
        return CacheRead::Corrupt;
      }
    }
  } else {
    ok = ok && r.array(cells) && r.finish();
    if (ok) {
      try {
        loaded.search.restore(loaded.points, geometry, std::move(cells));
      } catch (const Error& e) {
        why = e.what();
        return CacheRead::Corrupt;
      }
    }
  }
  if (!ok) {
    why = r.why();
    return CacheRead::Corrupt;
  }
  if (loaded.points.empty() || (!loaded.normals.empty() && !loaded.hasNormals())) {
    why = "the map has no points, or not one normal per point";
    return CacheRead::Corrupt;
  }
  map = std::move(loaded);
  return CacheRead::Ok;
}

template <int Dim, class Search>
void writeMap(const std::string& path, std::string_view kind, std::uint64_t key,
              const ReferenceMap<Dim, Search>& map) {
  CacheWriter w(kind, key);
  w.array(map.points);
  w.array(map.normals);
  writeSearch(w, map.search);
  w.write(path);
}

}  // namespace map_cache_detail

/// The map loaded from the cache at `path` when it holds the map for `key`; otherwise
/// `build()` and the cache (re)written. `path` empty: just build(). The outcome goes to
/// `report` when given.
template <class Map, class Build>
Map cachedMap(const std::string& path, std::string_view kind, std::uint64_t key, Build&& build,
              MapCacheReport* report) {
  MapCacheReport local;
  MapCacheReport& out = report ? *report : local;
  out = MapCacheReport{};
  out.path = path;
  if (path.empty()) return build();
  Map map;
  std::string why;
  const CacheRead read = map_cache_detail::readMap(path, kind, key, map, why);
  if (read == CacheRead::Ok) {
    out.status = MapCacheStatus::Loaded;
    return map;
  }
  out.status = read == CacheRead::Missing ? MapCacheStatus::Created
               : read == CacheRead::Stale ? MapCacheStatus::RebuiltStale
                                          : MapCacheStatus::RebuiltCorrupt;
  if (read != CacheRead::Missing) out.reason = why;
  map = build();
  try {
    map_cache_detail::writeMap(path, kind, key, map);
  } catch (const Error& e) {
    out.status = MapCacheStatus::WriteFailed;
    out.reason = (out.reason.empty() ? std::string() : out.reason + "; then ") + e.what();
  }
  return map;
}

/// The key of a planar map prepared from `grid`: every cell and the grid's geometry, and the
/// preparation's parameters.
inline std::uint64_t planarMapCacheKey(const OccupancyGrid& grid, double normal_radius,
                                       float lookup_resolution, float reach) {
  CacheHash h;
  h.text(map_cache_detail::kPlanarLookupGridKind);
  h.value(grid.resolution);
  const Eigen::Matrix3d origin = grid.origin.matrix();
  h.bytes(origin.data(), sizeof(double) * 9);
  h.value(grid.width);
  h.value(grid.height);
  h.array(grid.cells);
  h.value(normal_radius);
  h.value(lookup_resolution);
  h.value(reach);
  return h.digest();
}

/// The key of a spatial map prepared from `points` and `normals` (as taken from the cloud,
/// relative to `origin`) with the map section's parameters.
template <class MapConfig>
std::uint64_t spatialMapCacheKey(const std::vector<Eigen::Vector3f>& points,
                                 const std::vector<Eigen::Vector3f>& normals,
                                 const Eigen::Vector3d& origin, const MapConfig& map, float reach) {
  CacheHash h;
  h.text(map_cache_detail::kSpatialVoxelHashKind);
  h.array(points);
  h.array(normals);
  h.bytes(origin.data(), sizeof(double) * 3);
  h.value(map.voxel_size);
  h.value(map.normal_neighbours);
  h.value(map.search_resolution);
  h.value(reach);
  return h.digest();
}

}  // namespace drl
