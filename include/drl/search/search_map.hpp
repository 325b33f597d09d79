#pragma once
// What a Map policy is to the pipeline: points of one fixed-size Eigen type `Vec` (2D or 3D)
// and a search structure answering nearest(query) (drl/search/nearest.hpp). PlanarMap and
// SpatialMap are the ready-made ones; registrations, validators and global estimators may
// require more of the map (normals, per-map data prepared once).

#include <concepts>

#include "drl/search/nearest.hpp"

namespace drl {

template <class M>
concept SearchMap = requires(const M& m, const typename M::Vec& q) {
  requires M::Vec::RowsAtCompileTime == 2 || M::Vec::RowsAtCompileTime == 3;
  requires M::Vec::ColsAtCompileTime == 1;
  { m.search.nearest(q) } -> std::convertible_to<Nearest>;
  { m.empty() } -> std::convertible_to<bool>;
};

}  // namespace drl
