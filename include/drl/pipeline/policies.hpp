#pragma once
// The policy bundle of a Localizer (one type naming every slot of the pipeline, paper
// section 2, Figure 1). A bundle is any struct with member types named after the slots; a
// slot it does not name takes its default:
//   Map           required: the reference map (drl/search/search_map.hpp), e.g. SpatialMap<>
//   Preprocessor  required: input cloud -> source points (drl/filters/preprocessor.hpp)
//   Tracking      required: Registration (drl/registration/registration_policy.hpp)
//   Recovery      Registration, or NoStage (default)
//   Global        GlobalEstimator (drl/global/global_estimator.hpp), or NoStage (default)
//   Validator     Validator (drl/validation/validator.hpp), default EuclideanValidator
//   MapUpdater    MapUpdater (drl/mapping/map_updater.hpp), default NoMapUpdate
//   Observer      Observer (drl/pipeline/observer.hpp), default NoObserver
// Users derive from a ready-made bundle and override what they change:
//   struct MyPolicies : drl::SpatialPolicies<> { using Validator = MyValidator; };
//   drl::Localizer<MyPolicies> loc(...);
// or name the overrides inline, from the defaults or from another bundle:
//   drl::Localizer<drl::Policies<drl::WithMap<M>, drl::WithPreprocessor<P>,
//                                drl::WithTracking<drl::Gicp>>>
//   drl::Localizer<drl::Override<drl::SpatialPolicies<>, drl::WithObserver<MyObserver>>>

#include <Eigen/Core>

#include "drl/pipeline/stages.hpp"
#include "drl/validation/euclidean_validator.hpp"

namespace drl {

/// The defaults of the optional slots (Map, Preprocessor and Tracking have none).
struct DefaultPolicies {
  using Recovery = NoStage;
  using Global = NoStage;
  using Validator = EuclideanValidator;
  using MapUpdater = NoMapUpdate;
  using Observer = NoObserver;
};

/// A bundle naming the five stage slots, the others as in DefaultPolicies: what the ready-made
/// bundles (PlanarPolicies, SpatialPolicies) are, with their map, preprocessor and registrations.
template <class MapT, class PreprocessorT, class TrackingT, class RecoveryT, class GlobalT>
struct StagePolicies : DefaultPolicies {
  using Map = MapT;
  using Preprocessor = PreprocessorT;
  using Tracking = TrackingT;
  using Recovery = RecoveryT;
  using Global = GlobalT;
};

namespace detail {
/// The type of a required slot the bundle does not name (the Localizer's static_assert says so).
struct MissingPolicy {};
}  // namespace detail

// Named overrides: WithX<T>::Apply<Base> is Base with slot X = T.
#define DRL_POLICY_SLOT(Slot, Default)    \
  template <class T>                      \
  struct With##Slot {                     \
    template <class Base>                 \
    struct Apply : Base {                 \
      using Slot = T;                     \
    };                                    \
  };                                      \
  namespace detail {                      \
  template <class P>                      \
  struct Policy##Slot {                   \
    using type = Default;                 \
  };                                      \
  template <class P>                      \
  requires requires { typename P::Slot; } \
  struct Policy##Slot<P> {                \
    using type = typename P::Slot;        \
  };                                      \
  }
DRL_POLICY_SLOT(Map, MissingPolicy)
DRL_POLICY_SLOT(Preprocessor, MissingPolicy)
DRL_POLICY_SLOT(Tracking, MissingPolicy)
DRL_POLICY_SLOT(Recovery, NoStage)
DRL_POLICY_SLOT(Global, NoStage)
DRL_POLICY_SLOT(Validator, EuclideanValidator)
DRL_POLICY_SLOT(MapUpdater, NoMapUpdate)
DRL_POLICY_SLOT(Observer, NoObserver)
#undef DRL_POLICY_SLOT

namespace detail {
template <class Base, class... Overrides>
struct ApplyOverrides {
  using type = Base;
};
template <class Base, class First, class... Rest>
struct ApplyOverrides<Base, First, Rest...>
    : ApplyOverrides<typename First::template Apply<Base>, Rest...> {};

/// The point type of a map (Eigen::Vector3f for a missing or malformed one, so that only the
/// Localizer's static_assert reports it).
template <class M>
struct MapVec {
  using type = Eigen::Vector3f;
};
template <class M>
requires requires { typename M::Vec; }
struct MapVec<M> {
  using type = typename M::Vec;
};
}  // namespace detail

/// `Base` with the named overrides applied in order (a later one wins).
template <class Base, class... Overrides>
using Override = typename detail::ApplyOverrides<Base, Overrides...>::type;

/// The defaults with the named overrides applied.
template <class... Overrides>
using Policies = Override<DefaultPolicies, Overrides...>;

}  // namespace drl
