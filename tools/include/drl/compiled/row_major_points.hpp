#pragma once
// The row-major point arrays the Python module passes to the compiled localizers
// (configured_planar_localizers.hpp, configured_spatial_localizers.hpp).

#include <Eigen/Core>

namespace drl::compiled {

/// N x 3 row-major points, as NumPy arrays arrive (a drl cloud: drl/core/cloud_traits.hpp).
template <class Scalar>
using RowMajorPoints = Eigen::Map<const Eigen::Matrix<Scalar, Eigen::Dynamic, 3, Eigen::RowMajor>>;

}  // namespace drl::compiled
