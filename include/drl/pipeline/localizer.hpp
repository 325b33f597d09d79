#pragma once
// The localization pipeline of the paper (section 2, Figure 1) as one compile-time type:
//   preprocess -> guess from odometry -> tracking registration -> validation
//   -> (rejected) recovery registration -> validation      [gated, section 2.5]
//   -> (lost or no pose) global estimation -> refinement -> validation
//   -> map update on accepted poses (MapUpdater, throttled; section 2.6) -> report.
// Localizer<Policies> takes one policy bundle (drl/pipeline/policies.hpp); every slot is a
// concept checked here with a static_assert naming what a wrong type lacks. NoStage /
// NoMapUpdate / NoObserver are removed by `if constexpr`. Nothing allocates per update once
// the buffers have grown to the scan size.
//
// Map origin: UTM maps lie 10^5 - 10^6 m from their origin, where a float keeps only
// centimetres (at 4 000 000 m: 0.25 m). The map policy then stores float points relative to a
// map origin the Localizer keeps in double (setMapOrigin; makeSpatialMap picks one); stages
// register and validate in that local frame in float, and every pose crossing the API
// (setPose, pose(), reports, the global ranking) is in the map frame, converted at the
// boundary in double: a translation by the origin, exact at these magnitudes, no allocation.

#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <optional>
#include <type_traits>
#include <utility>
#include <vector>

#include "drl/core/error.hpp"
#include "drl/core/pose.hpp"
#include "drl/core/pose_hypothesis.hpp"
#include "drl/global/global_estimator.hpp"
#include "drl/global/hypothesis_ranking.hpp"
#include "drl/pipeline/covariance.hpp"
#include "drl/pipeline/global_report.hpp"
#include "drl/pipeline/localizer_config.hpp"
#include "drl/pipeline/map_update_step.hpp"
#include "drl/pipeline/observer.hpp"
#include "drl/pipeline/policies.hpp"
#include "drl/pipeline/policy_checks.hpp"
#include "drl/pipeline/update_report.hpp"
#include "drl/validation/validator.hpp"

namespace drl {

template <class Policies>
class Localizer {
 public:
  using PoliciesType = Policies;
  using MapType = typename detail::PolicyMap<Policies>::type;
  using PreprocessorType = typename detail::PolicyPreprocessor<Policies>::type;
  using TrackingType = typename detail::PolicyTracking<Policies>::type;
  using RecoveryType = typename detail::PolicyRecovery<Policies>::type;
  using GlobalType = typename detail::PolicyGlobal<Policies>::type;
  using ValidatorType = typename detail::PolicyValidator<Policies>::type;
  using MapUpdaterType = typename detail::PolicyMapUpdater<Policies>::type;
  using ObserverType = typename detail::PolicyObserver<Policies>::type;
  using Vec = typename detail::MapVec<MapType>::type;
  static constexpr bool kHasRecovery = !is_no_stage_v<RecoveryType>;
  static constexpr bool kHasGlobal = !is_no_stage_v<GlobalType>;
  static constexpr bool kHasMapUpdate = !std::is_same_v<MapUpdaterType, NoMapUpdate>;

  static_assert(checkPolicies<MapType, PreprocessorType, TrackingType, RecoveryType, GlobalType,
                              MapUpdaterType, ObserverType>());

  LocalizerConfig config;
  PreprocessorType preprocess;
  TrackingType tracking;
  [[no_unique_address]] RecoveryType recovery;
  [[no_unique_address]] GlobalType global;
  [[no_unique_address]] MapUpdaterType map_updater;
  [[no_unique_address]] ObserverType observer;
  [[no_unique_address]] ValidatorType validator;

  Localizer() = default;
  Localizer(MapType map, PreprocessorType p, TrackingType t, RecoveryType r = {},
            LocalizerConfig c = {})
      : Localizer(std::move(map), std::move(p), std::move(t), std::move(r), GlobalType{}, c) {}

  /// With a global stage (paper section 2.3): it runs when there is no pose and when tracking
  /// is lost, then tracking resumes from its result.
  Localizer(MapType map, PreprocessorType p, TrackingType t, RecoveryType r, GlobalType g,
            LocalizerConfig c = {})
      : config(c),
        preprocess(std::move(p)),
        tracking(std::move(t)),
        recovery(std::move(r)),
        global(std::move(g)),
        map_(std::move(map)) {
    prepareStages();
  }

  void setMap(MapType map) {
    map_ = std::move(map);
    map_update_.reset();
    prepareStages();
  }
  /// A map whose points are relative to `origin` (map frame, see the file comment).
  void setMap(MapType map, const Eigen::Vector3d& origin) {
    setMap(std::move(map));
    setMapOrigin(origin);
  }
  const MapType& map() const { return map_; }
  /// Sensor origin in the robot base frame, where the MapUpdater's rays start, for
  /// preprocessors that do not know it (a SpatialPreprocessor's sensor pose is used instead).
  void setSensorOrigin(const Eigen::Vector3d& in_base) { sensor_origin_ = in_base; }

  /// Origin of the map policy's local frame in the map frame. A pose already set stays the
  /// same pose in the map frame.
  void setMapOrigin(const Eigen::Vector3d& origin) {
    if (!origin.allFinite()) throw Error("localizer: map origin must be finite");
    if (pose_) pose_->translation() += origin_ - origin;
    origin_ = origin;
  }
  const Eigen::Vector3d& mapOrigin() const { return origin_; }

  /// Sets (or resets) the pose of the robot base in the map at `stamp`.
  void setPose(const Pose3& pose, double stamp) {
    if (!isFinite(pose) || !std::isfinite(stamp))
      throw Error("localizer: initial pose must be finite");
    pose_ = toLocal(pose);
    last_odometry_.reset();
    prev_odometry_.reset();
    last_stamp_ = stamp;
    last_valid_stamp_ = stamp;
    failures_ = 0;
    lost_ = false;
  }
  /// Forgets the pose: the next update starts from the global stage (or reports
  /// NotInitialized without one), as when the robot is known to have been moved.
  void clearPose() {
    pose_.reset();
    last_odometry_.reset();
    prev_odometry_.reset();
    failures_ = 0;
    lost_ = false;
  }
  bool hasPose() const { return pose_.has_value(); }
  /// The last accepted pose of the robot base in the map frame.
  std::optional<Pose3> pose() const {
    if (!pose_) return std::nullopt;
    return toMap(*pose_);
  }
  bool lost() const { return lost_; }

  /// One update: `cloud` in the robot base frame at `stamp`, `odometry` the base pose in the
  /// odometry frame at the same time (pass Identity every time to run without odometry).
  template <class Cloud>
  UpdateReport update(const Cloud& cloud, const Pose3& odometry, double stamp);

  /// Points of the last update after preprocessing (robot frame).
  const std::vector<Vec>& filteredCloud() const { return source_; }

  /// Every refined hypothesis of the last global-stage run, ranked, poses in the map frame
  /// (the report keeps the first GlobalReport::kMaxHypotheses of them).
  const HypothesisRanking& lastGlobalRanking() const { return ranking_; }

 private:
  using Clock = std::chrono::steady_clock;
  static double seconds(Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double>(b - a).count();
  }
  static Pose3 moved(Pose3 p, const Eigen::Vector3d& by) {
    p.translation() += by;
    return p;
  }
  Pose3 toLocal(const Pose3& p) const { return moved(p, -origin_); }
  Pose3 toMap(const Pose3& p) const { return moved(p, origin_); }
  /// The report's poses from the local frame to the map frame (once, when it is returned).
  void reportInMapFrame(UpdateReport& report) const {
    report.pose = toMap(report.pose);
    report.guess = toMap(report.guess);
    report.registration.pose = toMap(report.registration.pose);
    for (std::uint32_t k = 0; k < report.global.reported; ++k)
      report.global.hypotheses[k].pose = toMap(report.global.hypotheses[k].pose);
  }

  /// Stages that precompute per-map data (NDT cells, global-search grids) do it here, once.
  /// Defined outside the class, like update(): an explicit instantiation declaration
  /// (drl/pipeline/ready_made.hpp) then keeps the map preparation out of a user's file.
  void prepareStages();
  void updateMap(UpdateReport& report);
  /// Where this update's beams start (robot base frame): the preprocessor's sensor pose when
  /// it knows one, setSensorOrigin's otherwise.
  Eigen::Vector3d sensorInBase() const {
    if constexpr (requires { preprocess.sensorOrigin(); })
      return preprocess.sensorOrigin();
    else
      return sensor_origin_;
  }

  template <class Stage_, class Cloud>
  bool runStage(Stage stage, Stage_& reg, const ValidationConfig& vc, const Pose3& guess,
                const Cloud& input, UpdateReport& report);
  template <class Cloud>
  bool runGlobal(const Cloud& input, UpdateReport& report);
  void accept(const UpdateReport& report, const Pose3& odometry, double stamp) {
    pose_ = orthonormalized(report.registration.pose);
    last_odometry_ = odometry;
    last_valid_stamp_ = stamp;
    failures_ = 0;
    lost_ = false;
  }
  /// The mirrored-scan check applies to planar maps (LocalizerConfig::min_ratio_over_mirrored).
  static constexpr bool kMirrorable = requires { requires Vec::RowsAtCompileTime == 2; };
  /// fn(the preprocessed scan mirrored, y -> -y), with the validator's beam origin mirrored
  /// too for the time of the call.
  template <class Fn>
  decltype(auto) withMirroredScan(Fn&& fn) {
    mirrored_.assign(source_.begin(), source_.end());
    for (Vec& p : mirrored_) p.y() = -p.y();
    constexpr bool kHasOrigin = requires { validator.setSensorOrigin(Eigen::Vector3d{}); };
    if constexpr (kHasOrigin)
      validator.setSensorOrigin(sensorInBase().cwiseProduct(Eigen::Vector3d(1.0, -1.0, 1.0)));
    decltype(auto) result = fn(std::as_const(mirrored_));
    if constexpr (kHasOrigin) validator.setSensorOrigin(sensorInBase());
    return result;
  }
  /// After an accepted recovery: false (and the reason set) when the mirrored scan, registered
  /// from the same guess, fits the map as well or better (min_ratio_over_mirrored).
  template <class Cloud>
  bool beatsMirroredScan(const Pose3& guess, const Cloud& input, UpdateReport& trial) {
    if constexpr (kMirrorable && kHasRecovery) {
      if (config.min_ratio_over_mirrored <= 0.0) return true;
      const Validation mirrored = withMirroredScan([&](const std::vector<Vec>& m) {
        const auto t0 = Clock::now();
        const RegistrationResult r = recovery.align(map_, m, guess);
        const auto t1 = Clock::now();
        Validation v =
            validateWith(validator, config.recovery_validation, r, map_, m, guess, pose_, input);
        trial.timings.registration += seconds(t0, t1);
        trial.timings.validation += seconds(t1, Clock::now());
        return v;
      });
      if (trial.validation.inlier_ratio >= config.min_ratio_over_mirrored * mirrored.inlier_ratio)
        return true;
      trial.validation.accepted = false;
      trial.validation.reasons |= kRejectMirroredScan;
      return false;
    } else {
      (void)guess;
      (void)input;
      (void)trial;
      return true;
    }
  }
  /// Sets the preprocessor's sample size for this update from the time budget; returns it.
  std::uint32_t applyTimeBudget() {
    if constexpr (requires { preprocess.setMaxPoints(std::size_t{}); }) {
      config.time_budget.validate();
      if (budget_max_points_ == 0)  // the configured sample size is the most the budget uses
        budget_max_points_ = static_cast<std::uint32_t>(
            std::max<std::size_t>(1, std::min<std::size_t>(preprocess.maxPoints(), UINT32_MAX)));
      const std::uint32_t n = budget_.points(config.time_budget, budget_max_points_);
      preprocess.setMaxPoints(n);
      return n;
    } else {
      throw Error(
          "preprocessing.max_update_time: this Localizer's preprocessor has no sample size "
          "to adapt (setMaxPoints)");
    }
  }
  void fillCovariance(UpdateReport& r) const {
    r.covariance =
        poseCovariance<Vec::RowsAtCompileTime>(r.registration, config.covariance_inflation);
  }

  MapType map_;
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();  // of the map's local frame, map frame
  std::optional<Pose3> pose_;                         // last accepted pose (local frame)
  std::optional<Pose3> last_odometry_;                // odometry at the last accepted pose
  std::optional<Pose3> prev_odometry_;                // odometry at the previous update
  double last_stamp_ = -INFINITY;
  double last_valid_stamp_ = -INFINITY;
  std::uint32_t failures_ = 0;
  bool lost_ = false;
  std::vector<Vec> source_;
  std::vector<Vec> mirrored_;  // the mirrored-scan rival of global and recovery (3 DoF), reused
  HypothesisRanking ranking_;
  detail::MapUpdateStep<Vec> map_update_;
  Eigen::Vector3d sensor_origin_ = Eigen::Vector3d::Zero();  // base frame
  bool global_stale_ = false;  // the map changed since the global stage prepared for it
  UpdateTimeBudget budget_;
  std::uint32_t budget_max_points_ = 0;  // the preprocessor's sample size before the budget
};

// ---------------------------------------------------------------------------------------------

template <class P>
void Localizer<P>::prepareStages() {
  auto prepare = [this](auto& stage) {
    if constexpr (requires { stage.prepare(map_); }) stage.prepare(map_);
  };
  prepare(tracking);
  prepare(recovery);
  if (global_stale_ = pose_.has_value(); !global_stale_) prepare(global);
}

template <class P>
void Localizer<P>::updateMap(UpdateReport& report) {
  // An updater chosen at run time may be switched off: no copy, no time reported.
  if constexpr (requires { map_updater.active(); })
    if (!map_updater.active()) return;
  const auto t0 = Clock::now();
  report.map_updated = map_update_.run(map_updater, map_, source_, *pose_, sensorInBase(),
                                       report.stamp, config.map_update);
  // Per-map data of the tracking and recovery stages follows the map at once; the global
  // stage's (search grids, over the whole map) when it next runs, which is rare.
  if (report.map_updated) prepareStages();
  report.timings.map_update = seconds(t0, Clock::now());
}

template <class P>
template <class Stage_, class Cloud>
bool Localizer<P>::runStage(Stage stage, Stage_& reg, const ValidationConfig& vc,
                            const Pose3& guess, const Cloud& input, UpdateReport& report) {
  const auto t0 = Clock::now();
  report.registration = reg.align(map_, source_, guess);
  const auto t1 = Clock::now();
  report.validation =
      validateWith(validator, vc, report.registration, map_, source_, guess, pose_, input);
  const auto t2 = Clock::now();
  report.timings.registration += seconds(t0, t1);
  report.timings.validation += seconds(t1, t2);
  report.stage = stage;
  ++report.stages_run;
  if constexpr (StageObserver<ObserverType>)
    observer.onStage(stage, report.registration, report.validation);
  return report.validation.accepted;
}

}  // namespace drl

#include "drl/pipeline/localizer_global_step.inl"  // Localizer::runGlobal
#include "drl/pipeline/localizer_update_step.inl"  // Localizer::update
