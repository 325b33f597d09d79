#pragma once
// Cloud traits: the small contract through which any point storage plugs into drl without a
// copy (in the spirit of nanoflann's dataset adaptor and small_gicp's traits). A type is a
// cloud when CloudTraits<T> provides size(c) and point(c, i) (the position as float, what the
// registration hot path reads). Optional members, detected at compile time:
//   Scalar + position(c, i)   the position at the storage's own precision (double for maps
//                             in UTM coordinates, where float loses millimetres);
//   hasNormals(c) + normal(c, i), hasIntensity(c) + intensity(c, i),
//   hasCurvature(c) + curvature(c, i).
// Specialisations here cover std::vector of any 3D point type (drl/core/point_traits.hpp:
// Eigen 3-vectors of float or double, or a user type with PointTraits), Eigen matrices with 3
// rows or 3 columns (and their Maps); drl/core/point_cloud.hpp adds drl::PointCloud and the
// PCL adapter (drl/adapters/pcl_cloud.hpp) pcl::PointCloud<P>.

#include <Eigen/Core>
#include <concepts>
#include <cstddef>
#include <type_traits>
#include <vector>

#include "drl/core/point_traits.hpp"

namespace drl {

template <class T, class Enable = void>
struct CloudTraits;  // deliberately undefined: specialise it to make a type a cloud

// std::vector<P> of a 3D point type P, any allocator; normals, intensity and curvature when P
// has them.
template <class P, class Alloc>
struct CloudTraits<std::vector<P, Alloc>, std::enable_if_t<Point3<P>>> {
  using Cloud = std::vector<P, Alloc>;
  using Point = P;
  using Scalar = point_scalar_t<P>;
  using Vec = Eigen::Matrix<Scalar, 3, 1>;
  static std::size_t size(const Cloud& c) { return c.size(); }
  static Eigen::Vector3f point(const Cloud& c, std::size_t i) {
    return PointTraits<P>::position(c[i]).template cast<float>();
  }
  static Vec position(const Cloud& c, std::size_t i) {
    return PointTraits<P>::position(c[i]).template cast<Scalar>();
  }
  static bool hasNormals(const Cloud&) requires PointWithNormal<P> { return true; }
  static Eigen::Vector3f normal(const Cloud& c, std::size_t i) requires PointWithNormal<P> {
    return PointTraits<P>::normal(c[i]).template cast<float>();
  }
  static bool hasIntensity(const Cloud&) requires PointWithIntensity<P> { return true; }
  static float intensity(const Cloud& c, std::size_t i) requires PointWithIntensity<P> {
    return static_cast<float>(PointTraits<P>::intensity(c[i]));
  }
  static bool hasCurvature(const Cloud&) requires PointWithCurvature<P> { return true; }
  static float curvature(const Cloud& c, std::size_t i) requires PointWithCurvature<P> {
    return static_cast<float>(PointTraits<P>::curvature(c[i]));
  }
};

namespace detail {
template <class M>
constexpr bool is_eigen_dense_v = std::is_base_of_v<Eigen::DenseBase<M>, M>;
}  // namespace detail

// Eigen matrices and maps: 3 x N (column per point) or N x 3 (row per point).
template <class M>
struct CloudTraits<M, std::enable_if_t<detail::is_eigen_dense_v<M>>> {
  static_assert(
      M::RowsAtCompileTime == 3 || M::ColsAtCompileTime == 3,
      "drl: an Eigen matrix used as a cloud must have 3 rows (3 x N) or 3 columns (N x 3) "
      "fixed at compile time");
  using Scalar = typename M::Scalar;
  static constexpr bool column_major_points = M::RowsAtCompileTime == 3;
  static std::size_t size(const M& m) {
    return static_cast<std::size_t>(column_major_points ? m.cols() : m.rows());
  }
  static Eigen::Matrix<Scalar, 3, 1> position(const M& m, std::size_t i) {
    const auto k = static_cast<Eigen::Index>(i);
    if constexpr (column_major_points) {
      return m.col(k);
    } else {
      return m.row(k).transpose();
    }
  }
  static Eigen::Vector3f point(const M& m, std::size_t i) {
    return position(m, i).template cast<float>();
  }
};

template <class C>
concept Cloud = requires(const C& c, std::size_t i) {
  { CloudTraits<C>::size(c) } -> std::convertible_to<std::size_t>;
  { CloudTraits<C>::point(c, i) } -> std::convertible_to<Eigen::Vector3f>;
};

template <class C>
concept CloudWithNormals = Cloud<C> && requires(const C& c, std::size_t i) {
  { CloudTraits<C>::hasNormals(c) } -> std::convertible_to<bool>;
  { CloudTraits<C>::normal(c, i) } -> std::convertible_to<Eigen::Vector3f>;
};

template <class C>
concept CloudWithIntensity = Cloud<C> && requires(const C& c, std::size_t i) {
  { CloudTraits<C>::hasIntensity(c) } -> std::convertible_to<bool>;
  { CloudTraits<C>::intensity(c, i) } -> std::convertible_to<float>;
};

template <class C>
concept CloudWithCurvature = Cloud<C> && requires(const C& c, std::size_t i) {
  { CloudTraits<C>::hasCurvature(c) } -> std::convertible_to<bool>;
  { CloudTraits<C>::curvature(c, i) } -> std::convertible_to<float>;
};

namespace detail {
template <class C>
struct CloudScalar {
  using type = float;
};
template <class C>
requires requires { typename CloudTraits<C>::Scalar; }
struct CloudScalar<C> {
  using type = typename CloudTraits<C>::Scalar;
};
}  // namespace detail

/// The precision the cloud stores its positions at (float when the traits do not say).
template <Cloud C>
using cloud_scalar_t = typename detail::CloudScalar<C>::type;

template <Cloud C>
std::size_t cloudSize(const C& c) {
  return CloudTraits<C>::size(c);
}

template <Cloud C>
Eigen::Vector3f cloudPoint(const C& c, std::size_t i) {
  return CloudTraits<C>::point(c, i);
}

/// The position at the cloud's own precision (cloud_scalar_t<C>).
template <Cloud C>
Eigen::Matrix<cloud_scalar_t<C>, 3, 1> cloudPosition(const C& c, std::size_t i) {
  if constexpr (requires { CloudTraits<C>::position(c, i); }) {
    return CloudTraits<C>::position(c, i);
  } else {
    return CloudTraits<C>::point(c, i).template cast<cloud_scalar_t<C>>();
  }
}

/// True when the cloud type can carry normals and this instance does.
template <Cloud C>
bool cloudHasNormals([[maybe_unused]] const C& c) {
  if constexpr (CloudWithNormals<C>) return CloudTraits<C>::hasNormals(c);
  return false;
}

/// True when the cloud type can carry intensities and this instance does.
template <Cloud C>
bool cloudHasIntensity([[maybe_unused]] const C& c) {
  if constexpr (CloudWithIntensity<C>) return CloudTraits<C>::hasIntensity(c);
  return false;
}

/// True when the cloud type can carry curvatures and this instance does.
template <Cloud C>
bool cloudHasCurvature([[maybe_unused]] const C& c) {
  if constexpr (CloudWithCurvature<C>) return CloudTraits<C>::hasCurvature(c);
  return false;
}

}  // namespace drl
