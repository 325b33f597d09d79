#pragma once
// The Validator policy (paper section 2.5): decides whether a registration result is a pose
// to accept, and says why not. Two forms; the Localizer uses the richer one a type provides:
//   Validation validate(const ValidationConfig&, const RegistrationResult&, const Map&,
//                       const std::vector<Map::Vec>& source, const Pose3& guess,
//                       const std::optional<Pose3>& last_accepted);
//   ... the same, plus `const InputCloud& input`: the cloud as given to Localizer::update()
//       (robot base frame, before preprocessing), for per-point attributes such as intensity
//       read through its traits (drl/core/cloud_traits.hpp).
// `source` is the preprocessed cloud the registration aligned; `guess` the pose it started
// from; `last_accepted` the last accepted pose (none for global hypotheses). Each stage has
// its own ValidationConfig (drl/pipeline/localizer_config.hpp).
//
//   struct EnoughCorrespondences {
//     template <class Map>
//     Validation validate(const ValidationConfig&, const RegistrationResult& r, const Map&,
//                         const std::vector<typename Map::Vec>& source, const Pose3&,
//                         const std::optional<Pose3>&) const {
//       Validation v;
//       v.points = static_cast<std::uint32_t>(source.size());
//       v.inliers = r.correspondences;
//       v.inlier_ratio = v.points ? double(v.inliers) / v.points : 0.0;
//       v.accepted = r.usable() && v.inlier_ratio >= 0.5;
//       if (!v.accepted) v.reasons |= kRejectInlierRatio;
//       return v;
//     }
//   };

#include <concepts>
#include <optional>
#include <vector>

#include "drl/core/pose.hpp"
#include "drl/registration/registration_result.hpp"
#include "drl/validation/validation.hpp"
#include "drl/validation/validation_config.hpp"

namespace drl {

template <class V, class Map>
concept Validator = requires(V& v, const ValidationConfig& c, const RegistrationResult& r,
                             const Map& map, const std::vector<typename Map::Vec>& source,
                             const Pose3& guess, const std::optional<Pose3>& last) {
  { v.validate(c, r, map, source, guess, last) } -> std::same_as<Validation>;
};

template <class V, class Map, class InputCloud>
concept ValidatorWithInput = requires(V& v, const ValidationConfig& c, const RegistrationResult& r,
                                      const Map& map, const std::vector<typename Map::Vec>& source,
                                      const Pose3& guess, const std::optional<Pose3>& last,
                                      const InputCloud& input) {
  { v.validate(c, r, map, source, guess, last, input) } -> std::same_as<Validation>;
};

/// Validates with the input cloud when the validator takes it, without it otherwise.
template <class V, class Map, class InputCloud>
requires Validator<V, Map> || ValidatorWithInput<V, Map, InputCloud> Validation
validateWith(V& validator, const ValidationConfig& c, const RegistrationResult& r, const Map& map,
             const std::vector<typename Map::Vec>& source, const Pose3& guess,
             const std::optional<Pose3>& last, const InputCloud& input) {
  if constexpr (ValidatorWithInput<V, Map, InputCloud>) {
    return validator.validate(c, r, map, source, guess, last, input);
  } else {
    (void)input;
    return validator.validate(c, r, map, source, guess, last);
  }
}

}  // namespace drl
