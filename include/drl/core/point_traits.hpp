#pragma once
// Point traits: what drl needs to know about one point type (in the spirit of small_gicp's
// traits). PointTraits<P> provides the scalar, the dimension and position(p); a point type may
// also provide normal(p), intensity(p) and curvature(p), which are detected at compile time.
// Eigen fixed-size column vectors (float or double, any dimension) are point types here; a
// cloud of points (std::vector<P>, drl/core/cloud_traits.hpp) needs dimension 3.
//
//   struct LidarPoint { double x, y, z; float intensity; };
//   template <> struct drl::PointTraits<LidarPoint> {
//     using Scalar = double;
//     static constexpr int kDimension = 3;
//     static Eigen::Vector3d position(const LidarPoint& p) { return {p.x, p.y, p.z}; }
//     static float intensity(const LidarPoint& p) { return p.intensity; }
//   };

#include <Eigen/Core>
#include <concepts>
#include <type_traits>

namespace drl {

template <class P, class Enable = void>
struct PointTraits;  // deliberately undefined: specialise it to make a type a point

template <class S, int D, int Options>
struct PointTraits<Eigen::Matrix<S, D, 1, Options, D, 1>, std::enable_if_t<(D > 0)>> {
  using Scalar = S;
  static constexpr int kDimension = D;
  static const Eigen::Matrix<S, D, 1, Options, D, 1>& position(
      const Eigen::Matrix<S, D, 1, Options, D, 1>& p) {
    return p;
  }
};

template <class P>
concept PointType = requires(const P& p) {
  typename PointTraits<P>::Scalar;
  requires std::is_floating_point_v<typename PointTraits<P>::Scalar>;
  { PointTraits<P>::kDimension } -> std::convertible_to<int>;
  // Any Eigen expression of the dimension (its scalar is cast where drl reads it).
  {
    PointTraits<P>::position(p).template cast<typename PointTraits<P>::Scalar>()
    } -> std::convertible_to<
        Eigen::Matrix<typename PointTraits<P>::Scalar, PointTraits<P>::kDimension, 1>>;
};

template <class P>
inline constexpr int point_dimension_v = PointTraits<P>::kDimension;

template <class P>
using point_scalar_t = typename PointTraits<P>::Scalar;

/// A 3D point type: what a drl cloud holds.
template <class P>
concept Point3 = PointType<P> && PointTraits<P>::kDimension == 3;

template <class P>
concept PointWithNormal = PointType<P> && requires(const P& p) {
  {
    PointTraits<P>::normal(p).template cast<float>()
    } -> std::convertible_to<Eigen::Matrix<float, point_dimension_v<P>, 1>>;
};

template <class P>
concept PointWithIntensity = PointType<P> && requires(const P& p) {
  { PointTraits<P>::intensity(p) } -> std::convertible_to<float>;
};

template <class P>
concept PointWithCurvature = PointType<P> && requires(const P& p) {
  { PointTraits<P>::curvature(p) } -> std::convertible_to<float>;
};

}  // namespace drl
