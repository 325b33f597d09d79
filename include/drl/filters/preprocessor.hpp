#pragma once
// The Preprocessor policy (paper section 2.2): turns the cloud given to Localizer::update()
// (robot base frame, any drl cloud type) into the points the stages register, in the map's
// point type (Eigen::Vector2f for planar maps, Eigen::Vector3f for spatial ones). `out` is the
// Localizer's buffer, reused across updates: a preprocessor that only clears and refills it
// does not allocate once warm.
//
//   struct PassThrough {
//     void apply(const std::vector<Eigen::Vector3f>& in, std::vector<Eigen::Vector3f>& out) {
//       out.assign(in.begin(), in.end());
//     }
//   };

#include <vector>

namespace drl {

template <class P, class InputCloud, class Vec>
concept Preprocessor = requires(P& p, const InputCloud& in, std::vector<Vec>& out) {
  p.apply(in, out);
};

}  // namespace drl
