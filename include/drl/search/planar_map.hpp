#pragma once
// The 2D reference map (ReferenceMap<2>), by default with the O(1) lookup grid; fromCloud()
// takes the PlanarMapCloud of planarMapFromGrid().

#include "drl/filters/grid_map_normals.hpp"
#include "drl/search/lookup_grid.hpp"
#include "drl/search/reference_map.hpp"

namespace drl {

template <class Search = LookupGrid2>
using PlanarMap = ReferenceMap<2, Search>;

}  // namespace drl
