#pragma once
// A registration policy whose objective is picked at run time from two compile-time ones,
// e.g. Icp2<PointToLine> or Icp2<PointToPoint> as the configuration asks.
//
// Why: the objectives are compile-time policies, so a program that honours the
// configuration's tracking.objective and recovery.objective otherwise instantiates the whole
// Localizer once per combination (4 per global stage), which made drl_localize one of the
// slowest translation units to compile (drl/pipeline/configured_planar_localizer.hpp and
// configured_spatial_localizer.hpp use it). Behind this wrapper there is one Localizer type per
// global stage; each update still runs exactly the chosen policy's align() (one branch per
// call, no virtual dispatch), so the poses are those of the dedicated type.

#include <utility>

#include "drl/core/pose.hpp"
#include "drl/registration/registration_result.hpp"

namespace drl {

template <class First, class Second>
class EitherRegistration {
 public:
  EitherRegistration() = default;
  /// Both policies from the same configuration (Icp2Config, Icp3Config); `First` is used
  /// until useFirst(false).
  template <class Config>
  explicit EitherRegistration(const Config& config) : first_(config), second_(config) {}

  void useFirst(bool yes) { use_first_ = yes; }
  bool usesFirst() const { return use_first_; }

  template <class Map, class Source>
  RegistrationResult align(const Map& map, const Source& source, const Pose3& guess) const {
    return use_first_ ? first_.align(map, source, guess) : second_.align(map, source, guess);
  }

  /// Per-map precomputation, forwarded when a policy has it (the Localizer calls prepare()
  /// only on policies that provide it).
  template <class Map>
  requires(
      requires(First& f, const Map& m) { f.prepare(m); } ||
      requires(Second & s, const Map& m) { s.prepare(m); }) void prepare(const Map& map) {
    if constexpr (requires { first_.prepare(map); }) first_.prepare(map);
    if constexpr (requires { second_.prepare(map); }) second_.prepare(map);
  }

 private:
  First first_;
  Second second_;
  bool use_first_ = true;
};

}  // namespace drl
