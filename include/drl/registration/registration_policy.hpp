#pragma once
// The Registration policy (paper section 2.4): refines a pose guess by aligning the
// preprocessed source (robot frame, the map's point type) to the map. The Localizer's tracking
// and recovery stages and the refinement of global hypotheses all call it the same way:
//   RegistrationResult align(const Map& map, const std::vector<Map::Vec>& source,
//                            const Pose3& guess);
// The result's pose is the robot base in the map; converged / termination, correspondences,
// rmse and the 6 x 6 information matrix (for the covariance) are filled as far as the method
// knows them. A registration that needs per-map data may add prepare(map), which the
// Localizer calls once per map.
//
//   struct StayPut {  // a registration that trusts the guess
//     template <class Map>
//     RegistrationResult align(const Map&, const std::vector<typename Map::Vec>& source,
//                              const Pose3& guess) const {
//       RegistrationResult r;
//       r.pose = guess;
//       r.termination = Termination::Converged;
//       r.correspondences = static_cast<std::uint32_t>(source.size());
//       return r;
//     }
//   };

#include <concepts>
#include <vector>

#include "drl/core/pose.hpp"
#include "drl/registration/registration_result.hpp"

namespace drl {

template <class R, class Map>
concept Registration = requires(R& r, const Map& map, const std::vector<typename Map::Vec>& source,
                                const Pose3& guess) {
  { r.align(map, source, guess) } -> std::same_as<RegistrationResult>;
};

}  // namespace drl
