#pragma once
// The check a cloud type meets where drl first uses it (Localizer::update, map builders):
// one static_assert whose message says what the type lacks, instead of a page of template
// errors from deep inside a filter.

#include <type_traits>
#include <vector>

#include "drl/core/cloud_traits.hpp"
#include "drl/core/point_traits.hpp"

namespace drl {

namespace detail {
template <class C>
struct VectorElement {
  using type = void;
};
template <class P, class A>
struct VectorElement<std::vector<P, A>> {
  using type = P;
};
}  // namespace detail

/// Fails to compile, with a message naming what is missing, unless C is a drl cloud.
template <class C>
constexpr bool checkCloud() {
  using P = typename detail::VectorElement<C>::type;
  if constexpr (PointType<P>) {
    static_assert(Point3<P>,
                  "drl: the cloud's point type is not 3D: PointTraits<P>::kDimension must be 3 "
                  "(planar scans enter drl as 3D points with z = 0)");
  } else {
    static_assert(Cloud<C>,
                  "drl: this type is not a cloud: specialise drl::CloudTraits<C> with size(c) and "
                  "point(c, i), give its point type drl::PointTraits, or include the adapter "
                  "(e.g. drl/adapters/pcl_cloud.hpp)");
  }
  return true;
}

}  // namespace drl
