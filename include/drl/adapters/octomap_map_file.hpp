#pragma once
// An OctoMap file (.bt or .ot, as octomap_server, octovis or drl_localize_3d --save-map write
// them) as a localization map: the centres of its occupied voxels at the finest level, a
// point map for the 6 DoF pipeline (normals are estimated from the points, as for a PCD map
// without normals). The bytes are checked first (drl/io/octomap_file_check.hpp): OctoMap's
// readers load a truncated .ot file as a smaller tree without an error, so every file is
// validated before OctoMap parses it, and a bad file is a drl::Error naming it, never a
// partial map.
//
// Keys: a voxel with OctoMap key k holds the points p with floor(p / res) = k - 2^15, the key
// drl's occupancy voxels use (drl/adapters/octomap_occupancy.hpp): a map loaded from a file
// drl saved seeds the occupancy updater with the same occupied voxels. A pruned leaf (eight
// equal children merged, depth < 16) stands for all its finest voxels and yields each of
// their centres.

#include <octomap/OcTree.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <sstream>
#include <string>
#include <utility>

#include "drl/core/error.hpp"
#include "drl/core/point_cloud.hpp"
#include "drl/io/octomap_file_check.hpp"

namespace drl {

struct OctoMapMap {
  PointCloud occupied;          // centres of the occupied finest voxels, in the file's frame
  double resolution = 0.0;      // m
  std::size_t free_voxels = 0;  // finest voxels the file knows to be free (not in the map)
};

/// True for the file names drl reads as OctoMap maps (.bt, .ot).
inline bool isOctoMapPath(const std::filesystem::path& path) {
  const std::string ext = path.extension().string();
  return ext == ".bt" || ext == ".ot";
}

/// Reads an OctoMap file as a point map. `occupied_threshold` classifies the log-odds of a
/// .ot file, which does not store the threshold it was built with (a .bt file stores each
/// leaf's state). `max_points` bounds the expansion of pruned leaves (a file of a few bytes
/// can describe a solid kilometre). Throws drl::Error naming the file on a missing or
/// unreadable file, bad bytes (see checkOctoMapFile), no occupied voxel, or too many.
inline OctoMapMap loadOctoMapFile(const std::filesystem::path& path,
                                  double occupied_threshold = 0.5,
                                  std::size_t max_points = std::size_t{50'000'000}) {
  const std::string name = path.string();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw Error("cannot read OctoMap file '" + name + "': " +
                (std::filesystem::exists(path, ec) ? "not a regular file" : "no such file"));
  if (!isOctoMapPath(path))
    throw Error("OctoMap file '" + name + "': the name must end in .bt or .ot");
  if (!(occupied_threshold > 0.0 && occupied_threshold < 1.0))
    throw Error("OctoMap file '" + name + "': the occupied threshold must be in (0, 1)");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("cannot open OctoMap file '" + name + "'");
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw Error("cannot read OctoMap file '" + name + "'");
  const OctoMapFileHeader header = checkOctoMapFile(bytes, name);
  if (header.binary != (path.extension() == ".bt"))
    throw Error("OctoMap file '" + name + "': a " + (header.binary ? "binary" : "full") +
                " tree in a file named " + path.extension().string());

  std::istringstream stream(std::move(bytes), std::ios::binary);
  std::unique_ptr<octomap::OcTree> tree;
  if (header.binary) {
    tree = std::make_unique<octomap::OcTree>(header.resolution);
    if (!tree->readBinary(stream)) throw Error("OctoMap could not read '" + name + "'");
  } else {
    std::unique_ptr<octomap::AbstractOcTree> read(octomap::AbstractOcTree::read(stream));
    auto* as_tree = dynamic_cast<octomap::OcTree*>(read.get());
    if (as_tree == nullptr) throw Error("OctoMap could not read '" + name + "'");
    read.release();
    tree.reset(as_tree);
  }
  if (tree->size() != header.nodes)
    throw Error("OctoMap file '" + name + "': OctoMap read " + std::to_string(tree->size()) +
                " of its " + std::to_string(header.nodes) + " nodes");
  tree->setOccupancyThres(header.binary ? 0.5 : occupied_threshold);

  OctoMapMap map;
  map.resolution = tree->getResolution();
  const int depth = static_cast<int>(tree->getTreeDepth());
  constexpr std::int64_t kHalf = 1 << 15;  // OctoMap's key of the voxel at floor(p / res) = 0
  for (auto it = tree->begin_leafs(); it != tree->end_leafs(); ++it) {
    const int levels_below = depth - static_cast<int>(it.getDepth());
    const std::int64_t span = std::int64_t{1} << levels_below;  // finest voxels per axis
    const std::size_t count = static_cast<std::size_t>(span * span * span);
    if (!tree->isNodeOccupied(*it)) {
      map.free_voxels += count;
      continue;
    }
    if (count > max_points - map.occupied.points.size())
      throw Error("OctoMap file '" + name + "': more than " + std::to_string(max_points) +
                  " occupied voxels at its resolution");
    const octomap::OcTreeKey first = it.getIndexKey();  // the leaf's lowest finest key
    for (std::int64_t z = 0; z < span; ++z)
      for (std::int64_t y = 0; y < span; ++y)
        for (std::int64_t x = 0; x < span; ++x) {
          const auto centre = [&](unsigned axis, std::int64_t step) {
            return static_cast<float>((static_cast<double>(first[axis] + step - kHalf) + 0.5) *
                                      map.resolution);
          };
          map.occupied.points.emplace_back(centre(0, x), centre(1, y), centre(2, z));
        }
  }
  if (map.occupied.empty())
    throw Error("OctoMap file '" + name + "' has no occupied voxel: nothing to localize against");
  return map;
}

}  // namespace drl
