#pragma once
// The checks a Localizer's policies meet where it instantiates them: one static_assert per
// concept, whose message names what the wrong type lacks (instead of a page of template errors
// from deep inside a stage). The concepts are in the headers of their layers.

#include <type_traits>

#include "drl/core/cloud_check.hpp"
#include "drl/filters/preprocessor.hpp"
#include "drl/global/global_estimator.hpp"
#include "drl/mapping/map_updater.hpp"
#include "drl/pipeline/observer.hpp"
#include "drl/pipeline/policies.hpp"
#include "drl/pipeline/stages.hpp"
#include "drl/registration/registration_policy.hpp"
#include "drl/search/search_map.hpp"
#include "drl/validation/validator.hpp"

namespace drl {

/// The slots of a policy bundle (drl/pipeline/policies.hpp); true or a compile error.
template <class Map, class Pre, class Tracking, class Recovery, class Global, class Updater,
          class Obs>
constexpr bool checkPolicies() {
  constexpr bool named = !std::is_same_v<Map, detail::MissingPolicy> &&
                         !std::is_same_v<Pre, detail::MissingPolicy> &&
                         !std::is_same_v<Tracking, detail::MissingPolicy>;
  static_assert(named,
                "drl::Localizer<Policies>: the policy bundle must name Map, Preprocessor and "
                "Tracking (e.g. struct P : drl::DefaultPolicies { using Map = ...; using "
                "Preprocessor = ...; using Tracking = ...; }), see drl/pipeline/policies.hpp");
  if constexpr (named) {
    static_assert(SearchMap<Map>,
                  "drl::Localizer: the Map policy needs a point type Vec (Eigen 2- or 3-vector), "
                  "empty() and a member `search` with nearest(Vec) -> drl::Nearest "
                  "(drl/search/search_map.hpp)");
    if constexpr (SearchMap<Map>) {
      static_assert(Registration<Tracking, Map>,
                    "drl::Localizer: the Tracking policy is not a Registration: it needs "
                    "RegistrationResult align(const Map&, const std::vector<Map::Vec>& source, "
                    "const Pose3& guess) (drl/registration/registration_policy.hpp)");
      static_assert(is_no_stage_v<Recovery> || Registration<Recovery, Map>,
                    "drl::Localizer: the Recovery policy is neither NoStage nor a Registration: "
                    "it needs RegistrationResult align(const Map&, const std::vector<Map::Vec>& "
                    "source, const Pose3& guess) (drl/registration/registration_policy.hpp)");
      static_assert(is_no_stage_v<Global> || GlobalEstimator<Global, Map>,
                    "drl::Localizer: the Global policy is neither NoStage nor a GlobalEstimator: "
                    "it needs estimate(const Map&, const std::vector<Map::Vec>& source[, const "
                    "std::optional<Pose3>& last]) returning std::vector<PoseHypothesis> "
                    "(drl/global/global_estimator.hpp)");
      static_assert(MapUpdater<Updater, Map>,
                    "drl::Localizer: the MapUpdater policy needs bool update(Map&, const "
                    "MapUpdate<Map::Vec>&) (drl/mapping/map_updater.hpp)");
    }
  }
  static_assert(Observer<Obs>,
                "drl::Localizer: the Observer policy needs onUpdate(const UpdateReport&) "
                "(drl/pipeline/observer.hpp)");
  return true;
}

/// What Localizer::update(cloud, ...) needs of the cloud type and of the policies that see it.
template <class Cloud, class Pre, class Valid, class Map>
constexpr bool checkUpdateInput() {
  static_assert(checkCloud<Cloud>());
  using Vec = typename detail::MapVec<Map>::type;
  static_assert(Preprocessor<Pre, Cloud, Vec>,
                "drl::Localizer: the Preprocessor policy needs apply(const Cloud& in, "
                "std::vector<Map::Vec>& out) for the cloud type given to update() "
                "(drl/filters/preprocessor.hpp)");
  static_assert(Validator<Valid, Map> || ValidatorWithInput<Valid, Map, Cloud>,
                "drl::Localizer: the Validator policy needs validate(const ValidationConfig&, "
                "const RegistrationResult&, const Map&, const std::vector<Map::Vec>& source, "
                "const Pose3& guess, const std::optional<Pose3>& last_accepted[, const Cloud& "
                "input]) returning exactly drl::Validation (drl/validation/validator.hpp)");
  return true;
}

}  // namespace drl
