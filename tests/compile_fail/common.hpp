// Shared by the compile-fail cases: a minimal map, preprocessor and registration, all correct,
// so that each case gets exactly one thing wrong.
#pragma once
#include <Eigen/Core>
#include <drl/pipeline/localizer.hpp>
#include <drl/search/kdtree.hpp>
#include <drl/search/spatial_map.hpp>
#include <vector>

namespace cf {
using Map = drl::SpatialMap<drl::KdTree3>;
struct PassThrough {
  template <class C>
  void apply(const C& in, std::vector<Eigen::Vector3f>& out) {
    out.clear();
    for (std::size_t i = 0; i < drl::cloudSize(in); ++i) out.push_back(drl::cloudPoint(in, i));
  }
};
struct StayPut {
  drl::RegistrationResult align(const Map&, const std::vector<Eigen::Vector3f>&,
                                const drl::Pose3& guess) const {
    drl::RegistrationResult r;
    r.pose = guess;
    r.termination = drl::Termination::Converged;
    return r;
  }
};
}  // namespace cf
