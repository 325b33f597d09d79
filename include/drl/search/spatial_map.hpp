#pragma once
// The 3D reference map (ReferenceMap<3>), by default with the kd-tree.

#include "drl/search/kdtree.hpp"
#include "drl/search/reference_map.hpp"

namespace drl {

template <class Search = KdTree3>
using SpatialMap = ReferenceMap<3, Search>;

}  // namespace drl
