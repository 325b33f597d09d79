#pragma once
// The on-disk cache of map features (drl/adapters/pcl_feature_global.hpp): the key (descriptor,
// a hash of the feature parameters and the map's content) and the file format.

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <type_traits>
#include <vector>

#include "drl/adapters/pcl_feature_types.hpp"

namespace drl {

namespace feature_detail {

struct Fnv1a {
  std::uint64_t h = 1469598103934665603ull;
  void bytes(const void* data, std::size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) {
      h ^= p[i];
      h *= 1099511628211ull;
    }
  }
  // 32-bit words at a time (the map content hash of prepare()).
  void words(const float* data, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) {
      h ^= std::bit_cast<std::uint32_t>(data[i]);
      h *= 1099511628211ull;
    }
  }
};

/// Content identity of a map, stored in the cache file: point count, bounding box and a hash
/// of the points and normals. O(map) to compute: only prepare() does, estimate() compares the
/// O(1) detail::MapKey (drl/registration/map_key.hpp) instead.
struct MapContentKey {
  std::uint64_t points = 0;
  std::array<float, 6> bbox{};  // min xyz, max xyz
  std::uint64_t hash = 0;
  bool operator==(const MapContentKey&) const = default;
};

template <class Vec>
MapContentKey contentKey(const std::vector<Vec>& points, const std::vector<Vec>* normals) {
  MapContentKey f;
  f.points = points.size();
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::max());
  Eigen::Vector3f hi = -lo;
  Fnv1a h;
  for (const Vec& p : points) {
    Eigen::Vector3f q = Eigen::Vector3f::Zero();
    q.head<Vec::RowsAtCompileTime>() = p;
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
    h.words(p.data(), Vec::RowsAtCompileTime);
  }
  if (normals) {
    for (const Vec& n : *normals) h.words(n.data(), Vec::RowsAtCompileTime);
  }
  if (points.empty()) lo = hi = Eigen::Vector3f::Zero();
  f.bbox = {lo.x(), lo.y(), lo.z(), hi.x(), hi.y(), hi.z()};
  f.hash = h.h;
  return f;
}

/// Canonical text of every parameter that changes the map features; its hash keys the cache.
inline std::string featureParameterText(const FeatureConfig& c, std::string_view descriptor,
                                        FeatureSpace space) {
  std::ostringstream s;
  s.precision(9);
  const auto& f = c.surface;
  const auto& k = c.keypoints;
  const auto& d = c.descriptor;
  s << "drl-features;descriptor=" << descriptor
    << ";space=" << (space == FeatureSpace::Planar ? "planar" : "spatial") << ";voxel=" << f.voxel
    << ";normal_radius=" << f.normal_radius << ";min_nn=" << f.min_normal_neighbours
    << ";keypoints=" << toString(k.method);
  switch (k.method) {
    case KeypointMethod::All:
      break;
    case KeypointMethod::Uniform:
      s << ";uniform_voxel=" << k.uniform_voxel;
      break;
    case KeypointMethod::Iss3d:
      s << ";iss=" << k.iss_salient_radius << ',' << k.iss_non_max_radius << ',' << k.iss_gamma_21
        << ',' << k.iss_gamma_32 << ',' << k.iss_min_neighbours << ',' << k.iss_planar_min_ratio;
      break;
    case KeypointMethod::Sift3d:
      s << ";sift=" << k.sift_min_scale << ',' << k.sift_octaves << ',' << k.sift_scales_per_octave
        << ',' << k.sift_min_contrast;
      break;
  }
  s << ";radius=" << d.radius << ";sc=" << d.shape_context_min_radius << ','
    << d.shape_context_density_radius;
  return s.str();
}

// --- cache file ------------------------------------------------------------------------------
// Layout (native endianness, float32): header, then per keypoint xyz, normal xyz and the
// descriptor, then an FNV-1a checksum of the payload. The whole file size is known from the
// header, so a truncated or padded file is detected before anything is allocated.

inline constexpr char kCacheMagic[8] = {'D', 'R', 'L', 'F', 'E', 'A', 'T', '\n'};
inline constexpr std::uint32_t kCacheVersion = 1;

struct CacheHeader {
  char magic[8];
  std::uint32_t version;
  std::uint32_t dimension;
  char descriptor[16];
  std::uint64_t parameter_hash;
  std::uint64_t map_points;
  float map_bbox[6];
  std::uint64_t map_hash;
  std::uint64_t keypoints;
  std::uint64_t surface_points;
};
static_assert(std::is_trivially_copyable_v<CacheHeader>);

struct CacheKey {
  std::string descriptor;
  int dimension = 0;
  std::uint64_t parameter_hash = 0;
  MapContentKey map;
};

enum class CacheRead { Ok, Missing, Stale, Corrupt };

inline CacheRead readFeatureCache(const std::string& path, const CacheKey& key, FeatureSet& out,
                                  std::string& why) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    why = "no cache file";
    return CacheRead::Missing;
  }
  const auto file_size = std::filesystem::file_size(path, ec);
  if (ec) {
    why = "cannot stat: " + ec.message();
    return CacheRead::Corrupt;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    why = "cannot open for reading";
    return CacheRead::Corrupt;
  }
  CacheHeader h{};
  if (file_size < sizeof(CacheHeader) || !in.read(reinterpret_cast<char*>(&h), sizeof h)) {
    why = "shorter than its header (" + std::to_string(file_size) + " bytes)";
    return CacheRead::Corrupt;
  }
  if (std::memcmp(h.magic, kCacheMagic, sizeof kCacheMagic) != 0) {
    why = "not a drl feature cache (bad magic)";
    return CacheRead::Corrupt;
  }
  if (h.version != kCacheVersion) {
    why = "format version " + std::to_string(h.version) + ", expected " +
          std::to_string(kCacheVersion);
    return CacheRead::Stale;
  }
  const std::string name(h.descriptor, strnlen(h.descriptor, sizeof h.descriptor));
  if (name != key.descriptor || static_cast<int>(h.dimension) != key.dimension) {
    why = "descriptor '" + name + "', expected '" + key.descriptor + "'";
    return CacheRead::Stale;
  }
  if (h.parameter_hash != key.parameter_hash) {
    why = "computed with other feature parameters";
    return CacheRead::Stale;
  }
  if (h.map_points != key.map.points || h.map_hash != key.map.hash ||
      std::memcmp(h.map_bbox, key.map.bbox.data(), sizeof h.map_bbox) != 0) {
    why = "computed for another map (" + std::to_string(h.map_points) + " points, this map has " +
          std::to_string(key.map.points) + ")";
    return CacheRead::Stale;
  }
  const std::uint64_t row = 6ull + h.dimension;
  const std::uint64_t max_rows = (file_size - sizeof(CacheHeader)) / (row * sizeof(float));
  if (h.keypoints > max_rows ||
      sizeof(CacheHeader) + h.keypoints * row * sizeof(float) + sizeof(std::uint64_t) !=
          file_size) {
    why = "size " + std::to_string(file_size) + " bytes does not match its " +
          std::to_string(h.keypoints) + " keypoints (truncated or overwritten)";
    return CacheRead::Corrupt;
  }
  std::vector<float> payload(static_cast<std::size_t>(h.keypoints * row));
  std::uint64_t checksum = 0;
  if (!in.read(reinterpret_cast<char*>(payload.data()),
               static_cast<std::streamsize>(payload.size() * sizeof(float))) ||
      !in.read(reinterpret_cast<char*>(&checksum), sizeof checksum)) {
    why = "read error";
    return CacheRead::Corrupt;
  }
  Fnv1a f;
  f.bytes(payload.data(), payload.size() * sizeof(float));
  if (f.h != checksum) {
    why = "checksum mismatch (the data was modified or damaged)";
    return CacheRead::Corrupt;
  }
  if (!std::all_of(payload.begin(), payload.end(), [](float v) { return std::isfinite(v); })) {
    why = "non-finite values";
    return CacheRead::Corrupt;
  }
  out = FeatureSet{};
  out.descriptor = name;
  out.dimension = static_cast<int>(h.dimension);
  out.surface_points = static_cast<std::size_t>(h.surface_points);
  out.points.reserve(static_cast<std::size_t>(h.keypoints));
  out.normals.reserve(static_cast<std::size_t>(h.keypoints));
  out.descriptors.reserve(static_cast<std::size_t>(h.keypoints * h.dimension));
  for (std::size_t i = 0; i < h.keypoints; ++i) {
    const float* r = payload.data() + i * row;
    out.points.emplace_back(r[0], r[1], r[2]);
    out.normals.emplace_back(r[3], r[4], r[5]);
    out.descriptors.insert(out.descriptors.end(), r + 6, r + row);
  }
  return CacheRead::Ok;
}

/// Writes through a temporary file and a rename, so a reader never sees a partial cache.
inline bool writeFeatureCache(const std::string& path, const CacheKey& key, const FeatureSet& set,
                              std::string& why) {
  CacheHeader h{};
  std::memcpy(h.magic, kCacheMagic, sizeof kCacheMagic);
  h.version = kCacheVersion;
  h.dimension = static_cast<std::uint32_t>(set.dimension);
  std::strncpy(h.descriptor, set.descriptor.c_str(), sizeof h.descriptor - 1);
  h.parameter_hash = key.parameter_hash;
  h.map_points = key.map.points;
  std::memcpy(h.map_bbox, key.map.bbox.data(), sizeof h.map_bbox);
  h.map_hash = key.map.hash;
  h.keypoints = set.size();
  h.surface_points = set.surface_points;
  std::vector<float> payload;
  payload.reserve(set.size() * (6 + static_cast<std::size_t>(set.dimension)));
  for (std::size_t i = 0; i < set.size(); ++i) {
    payload.insert(payload.end(), set.points[i].data(), set.points[i].data() + 3);
    payload.insert(payload.end(), set.normals[i].data(), set.normals[i].data() + 3);
    payload.insert(payload.end(), set.descriptor_data(i), set.descriptor_data(i) + set.dimension);
  }
  Fnv1a f;
  f.bytes(payload.data(), payload.size() * sizeof(float));
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) {
      why = "cannot open '" + tmp + "' for writing";
      return false;
    }
    out.write(reinterpret_cast<const char*>(&h), sizeof h);
    out.write(reinterpret_cast<const char*>(payload.data()),
              static_cast<std::streamsize>(payload.size() * sizeof(float)));
    out.write(reinterpret_cast<const char*>(&f.h), sizeof f.h);
    if (!out.flush()) {
      why = "write to '" + tmp + "' failed";
      return false;
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    why = "cannot rename '" + tmp + "' to '" + path + "'";
    return false;
  }
  return true;
}

}  // namespace feature_detail

}  // namespace drl
