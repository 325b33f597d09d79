#pragma once
// Cloud traits: the small contract through which any point storage plugs into drl without a
// copy (in the spirit of nanoflann's dataset adaptor and small_gicp's traits). A type is a
// cloud when CloudTraits<T> provides size(c) and point(c, i); it has normals when it also
// provides normal(c, i). Specialisations here cover std::vector of Eigen 3-vectors, Eigen
// matrices with 3 rows or 3 columns (and their Maps) and drl::PointCloud; the PCL adapter
// (drl/adapters/pcl_cloud.hpp) adds pcl::PointCloud<P>.

#include <Eigen/Core>
#include <concepts>
#include <cstddef>
#include <type_traits>
#include <vector>

namespace drl {

template <class T, class Enable = void>
struct CloudTraits;  // deliberately undefined: specialise it to make a type a cloud

// std::vector<Eigen::Matrix<S, 3, 1>> (float or double), any allocator.
template <class S, int Options, class Alloc>
struct CloudTraits<std::vector<Eigen::Matrix<S, 3, 1, Options, 3, 1>, Alloc>> {
  using Cloud = std::vector<Eigen::Matrix<S, 3, 1, Options, 3, 1>, Alloc>;
  static std::size_t size(const Cloud& c) { return c.size(); }
  static Eigen::Vector3f point(const Cloud& c, std::size_t i) { return c[i].template cast<float>(); }
};

namespace detail {
template <class M>
constexpr bool is_eigen_dense_v = std::is_base_of_v<Eigen::DenseBase<M>, M>;
}  // namespace detail

// Eigen matrices and maps: 3 x N (column per point) or N x 3 (row per point).
template <class M>
struct CloudTraits<M, std::enable_if_t<detail::is_eigen_dense_v<M>>> {
  static_assert(M::RowsAtCompileTime == 3 || M::ColsAtCompileTime == 3,
                "drl: an Eigen matrix used as a cloud must have 3 rows (3 x N) or 3 columns (N x 3) "
                "fixed at compile time");
  static constexpr bool column_major_points = M::RowsAtCompileTime == 3;
  static std::size_t size(const M& m) {
    return static_cast<std::size_t>(column_major_points ? m.cols() : m.rows());
  }
  static Eigen::Vector3f point(const M& m, std::size_t i) {
    const auto k = static_cast<Eigen::Index>(i);
    if constexpr (column_major_points) {
      return m.col(k).template cast<float>();
    } else {
      return m.row(k).transpose().template cast<float>();
    }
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

template <Cloud C>
std::size_t cloudSize(const C& c) {
  return CloudTraits<C>::size(c);
}

template <Cloud C>
Eigen::Vector3f cloudPoint(const C& c, std::size_t i) {
  return CloudTraits<C>::point(c, i);
}

/// True when the cloud type can carry normals and this instance does.
template <Cloud C>
bool cloudHasNormals(const C& c) {
  if constexpr (CloudWithNormals<C>) {
    return CloudTraits<C>::hasNormals(c);
  } else {
    (void)c;
    return false;
  }
}

}  // namespace drl
