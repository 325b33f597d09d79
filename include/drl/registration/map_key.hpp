#pragma once
// Identifies the map a policy or cache was prepared for, in O(1) per call: the revision of the
// map's search structure (KdTree draws a new one at every build, see search/kdtree.hpp; 0 for
// search structures without one), the point count and 8 evenly spaced points. A copy of the map
// (same content, same revision) is accepted; a rebuilt or different map is caught without
// touching its points. It is not a content hash: a cache loaded from a file keys on the content
// instead (drl/adapters/pcl_feature_cache.hpp).

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace drl::detail {

class MapKey {
 public:
  MapKey() {
    for (Eigen::Vector3f& s : samples_) s.setZero();
  }

  /// `Map`: SpatialMap or PlanarMap (points and a search structure).
  template <class Map>
  static MapKey of(const Map& map) {
    MapKey k = of(map.points);
    if constexpr (requires { map.search.revision(); }) k.revision_ = map.search.revision();
    return k;
  }

  /// From the points only (no revision).
  template <class Vec>
  static MapKey of(const std::vector<Vec>& points) {
    MapKey k;
    k.size_ = points.size();
    for (std::size_t i = 0; i < kSamples; ++i) {
      k.samples_[i].setZero();
      if (!points.empty()) {
        k.samples_[i].template head<Vec::RowsAtCompileTime>() =
            points[i * (points.size() - 1) / (kSamples - 1)];
      }
    }
    return k;
  }

  std::uint64_t revision() const { return revision_; }

  /// Whether `map` is the map this key was made of (a key made from points only ignores the
  /// map's revision).
  template <class Map>
  bool matches(const Map& map) const {
    return revision_ == 0 ? *this == of(map.points) : *this == of(map);
  }

  bool operator==(const MapKey& o) const {
    if (revision_ != o.revision_ || size_ != o.size_) return false;
    for (std::size_t i = 0; i < kSamples; ++i) {
      if (samples_[i] != o.samples_[i]) return false;
    }
    return true;
  }

 private:
  static constexpr std::size_t kSamples = 8;
  std::uint64_t revision_ = 0;
  std::size_t size_ = 0;
  Eigen::Vector3f samples_[kSamples];
};

}  // namespace drl::detail
