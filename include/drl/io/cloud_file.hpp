#pragma once
// One point cloud frame of a dataset cloud stream as a binary file (docs/dataset_format.md,
// "clouds"). Binary because a 200 000-point depth frame is 2.4 MB of float32 coordinates: as
// text it would be ~7 MB and take ~50 ms to parse, while one fread into the point vector takes
// about a millisecond. Layout, little-endian:
//
//   offset  size  field
//        0     8  magic "DRLCLOUD"
//        8     4  uint32 version = 1
//       12     4  uint32 flags: bit 0 normals, bit 1 intensities (other bits 0)
//       16     8  float64 stamp (s)
//       24     8  uint64 N, the number of points
//       32  12 N  float32 x y z of every point
//            12 N  float32 nx ny nz of every point   (when bit 0)
//             4 N  float32 intensity of every point  (when bit 1)
//
// Arrays rather than interleaved records so each one is read straight into the matching
// std::vector of drl::PointCloud. The file size must be exactly what the header announces, so a
// truncated (or over-long) file is reported, naming the file, instead of read as fewer points.

#include <Eigen/Core>
#include <bit>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include "drl/core/error.hpp"
#include "drl/core/point_cloud.hpp"

namespace drl {

struct CloudFileHeader {
  double stamp = 0.0;
  std::uint64_t points = 0;
  bool has_normals = false;
  bool has_intensities = false;
};

namespace cloud_file_detail {

inline constexpr char kMagic[8] = {'D', 'R', 'L', 'C', 'L', 'O', 'U', 'D'};
inline constexpr std::uint32_t kVersion = 1;
inline constexpr std::size_t kHeaderSize = 32;
inline constexpr std::uint32_t kNormals = 1u, kIntensities = 2u;
static_assert(sizeof(Eigen::Vector3f) == 12, "Eigen::Vector3f must be 3 packed floats");
static_assert(std::endian::native == std::endian::little || std::endian::native == std::endian::big,
              "mixed-endian hosts are not supported");

template <class T>
T byteswap(T v) {
  unsigned char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
  std::memcpy(&v, b, sizeof(T));
  return v;
}

/// File data is little-endian; on a big-endian host every 4-byte word is swapped in place.
inline void fixEndianFloats(float* data, std::size_t n) {
  if constexpr (std::endian::native == std::endian::big) {
    for (std::size_t i = 0; i < n; ++i) data[i] = byteswap(data[i]);
  } else {
    (void)data;
    (void)n;
  }
}

template <class T>
void put(unsigned char* at, T v) {
  if constexpr (std::endian::native == std::endian::big) v = byteswap(v);
  std::memcpy(at, &v, sizeof(T));
}

template <class T>
T get(const unsigned char* at) {
  T v;
  std::memcpy(&v, at, sizeof(T));
  if constexpr (std::endian::native == std::endian::big) v = byteswap(v);
  return v;
}

/// Closes the FILE on every path out of the reader and writer.
struct FileCloser {
  std::FILE* f;
  ~FileCloser() {
    if (f) std::fclose(f);
  }
};

inline void writeFloats(std::FILE* f, const float* data, std::size_t n, const std::string& path) {
  if (n == 0) return;  // an empty cloud has no data pointer, and fwrite must not get null
  bool ok = true;
  if constexpr (std::endian::native == std::endian::big) {
    for (std::size_t i = 0; i < n && ok; ++i) {
      const float v = byteswap(data[i]);
      ok = std::fwrite(&v, sizeof(float), 1, f) == 1;
    }
  } else {
    ok = std::fwrite(data, sizeof(float), n, f) == n;
  }
  if (!ok) throw Error("cloud file '" + path + "': write error");
}

inline void readFloats(std::FILE* f, float* data, std::size_t n, const std::string& path) {
  if (std::fread(data, sizeof(float), n, f) != n) {
    throw Error("cloud file '" + path + "': truncated (read error in the point data)");
  }
  fixEndianFloats(data, n);
}

}  // namespace cloud_file_detail

/// Size in bytes of a cloud file with n points.
inline std::uint64_t cloudFileSize(std::uint64_t n, bool normals, bool intensities) {
  return cloud_file_detail::kHeaderSize +
         n * (12u + (normals ? 12u : 0u) + (intensities ? 4u : 0u));
}

/// Writes a cloud file. Normals / intensities are stored when the cloud has one per point
/// (PointCloud::hasNormals(), intensities.size() == size()); a partial array is an error.
inline void writeCloudFile(const std::string& path, double stamp, const PointCloud& cloud) {
  namespace d = cloud_file_detail;
  const std::size_t n = cloud.points.size();
  if (!cloud.normals.empty() && cloud.normals.size() != n) {
    throw Error("cloud file '" + path + "': " + std::to_string(cloud.normals.size()) +
                " normals for " + std::to_string(n) + " points");
  }
  if (!cloud.intensities.empty() && cloud.intensities.size() != n) {
    throw Error("cloud file '" + path + "': " + std::to_string(cloud.intensities.size()) +
                " intensities for " + std::to_string(n) + " points");
  }
  const bool normals = n > 0 && cloud.normals.size() == n;
  const bool intensities = n > 0 && cloud.intensities.size() == n;
  unsigned char header[d::kHeaderSize];
  std::memcpy(header, d::kMagic, 8);
  d::put<std::uint32_t>(header + 8, d::kVersion);
  d::put<std::uint32_t>(header + 12,
                        (normals ? d::kNormals : 0u) | (intensities ? d::kIntensities : 0u));
  d::put<double>(header + 16, stamp);
  d::put<std::uint64_t>(header + 24, n);
  d::FileCloser file{std::fopen(path.c_str(), "wb")};
  if (!file.f) throw Error("cloud file '" + path + "': cannot create");
  if (std::fwrite(header, 1, d::kHeaderSize, file.f) != d::kHeaderSize) {
    throw Error("cloud file '" + path + "': write error");
  }
  d::writeFloats(file.f, cloud.points.empty() ? nullptr : cloud.points.front().data(), 3 * n, path);
  if (normals) d::writeFloats(file.f, cloud.normals.front().data(), 3 * n, path);
  if (intensities) d::writeFloats(file.f, cloud.intensities.data(), n, path);
  std::FILE* f = file.f;
  file.f = nullptr;
  if (std::fclose(f) != 0) throw Error("cloud file '" + path + "': write error");
}

namespace cloud_file_detail {

inline CloudFileHeader readHeader(std::FILE* f, const std::string& path) {
  unsigned char h[kHeaderSize];
  const std::size_t got = std::fread(h, 1, kHeaderSize, f);
  if (got != kHeaderSize) {
    throw Error("cloud file '" + path + "': truncated (" + std::to_string(got) +
                " bytes, the header alone is 32)");
  }
  if (std::memcmp(h, kMagic, 8) != 0) {
    throw Error("cloud file '" + path + "': not a drl cloud file (no DRLCLOUD magic)");
  }
  const auto version = get<std::uint32_t>(h + 8);
  if (version != kVersion) {
    throw Error("cloud file '" + path + "': version " + std::to_string(version) +
                ", this reader knows version 1");
  }
  const auto flags = get<std::uint32_t>(h + 12);
  if ((flags & ~(kNormals | kIntensities)) != 0) {
    throw Error("cloud file '" + path + "': unknown flags " + std::to_string(flags));
  }
  CloudFileHeader out;
  out.has_normals = (flags & kNormals) != 0;
  out.has_intensities = (flags & kIntensities) != 0;
  out.stamp = get<double>(h + 16);
  out.points = get<std::uint64_t>(h + 24);
  // Guards the size computation below against overflow from a corrupt count.
  if (out.points > (std::uint64_t{1} << 40)) {
    throw Error("cloud file '" + path + "': implausible point count " + std::to_string(out.points));
  }
  if (std::fseek(f, 0, SEEK_END) != 0) throw Error("cloud file '" + path + "': cannot seek");
  const long size = std::ftell(f);
  const std::uint64_t expected = cloudFileSize(out.points, out.has_normals, out.has_intensities);
  if (size < 0 || static_cast<std::uint64_t>(size) != expected) {
    throw Error("cloud file '" + path + "': " + std::to_string(size) + " bytes, but the header (" +
                std::to_string(out.points) + " points" + (out.has_normals ? " with normals" : "") +
                (out.has_intensities ? " with intensities" : "") + ") needs " +
                std::to_string(expected) +
                (size >= 0 && static_cast<std::uint64_t>(size) < expected ? " (truncated)" : ""));
  }
  if (std::fseek(f, static_cast<long>(kHeaderSize), SEEK_SET) != 0) {
    throw Error("cloud file '" + path + "': cannot seek");
  }
  return out;
}

}  // namespace cloud_file_detail

/// Reads only the header of a cloud file (and checks the file size against it).
inline CloudFileHeader readCloudFileHeader(const std::string& path) {
  cloud_file_detail::FileCloser file{std::fopen(path.c_str(), "rb")};
  if (!file.f) throw Error("cloud file '" + path + "': cannot open");
  return cloud_file_detail::readHeader(file.f, path);
}

/// Reads a cloud file into `out`, reusing its capacity (no allocation when `out` already held
/// a frame at least as large). Arrays the file does not have are left empty.
inline CloudFileHeader readCloudFile(const std::string& path, PointCloud& out) {
  namespace d = cloud_file_detail;
  d::FileCloser file{std::fopen(path.c_str(), "rb")};
  if (!file.f) throw Error("cloud file '" + path + "': cannot open");
  const CloudFileHeader h = d::readHeader(file.f, path);
  const auto n = static_cast<std::size_t>(h.points);
  out.points.resize(n);
  out.normals.resize(h.has_normals ? n : 0);
  out.intensities.resize(h.has_intensities ? n : 0);
  if (n > 0) {
    d::readFloats(file.f, out.points.front().data(), 3 * n, path);
    if (h.has_normals) d::readFloats(file.f, out.normals.front().data(), 3 * n, path);
    if (h.has_intensities) d::readFloats(file.f, out.intensities.data(), n, path);
  }
  return h;
}

}  // namespace drl
