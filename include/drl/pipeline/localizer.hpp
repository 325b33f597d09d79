#pragma once
// The localization pipeline of the paper (section 2, Figure 1) as one compile-time type:
//   preprocess -> guess from odometry -> tracking registration -> validation
//   -> (rejected) recovery registration -> validation      [gated, section 2.5]
//   -> (lost or no pose) global estimation -> refinement -> validation
//   -> map update on accepted poses -> report.
// Stages are policies; NoStage / NoMapUpdate / NoObserver are removed by `if constexpr`.
// Nothing allocates per update once the buffers have grown to the scan size.

#include <Eigen/LU>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <utility>
#include <vector>

#include "drl/core/cloud_traits.hpp"
#include "drl/core/error.hpp"
#include "drl/core/pose.hpp"
#include "drl/global/hypothesis_ranking.hpp"
#include "drl/core/pose_hypothesis.hpp"
#include "drl/pipeline/stages.hpp"
#include "drl/pipeline/update_report.hpp"
#include "drl/validation/euclidean_validator.hpp"
#include "drl/pipeline/localizer_config.hpp"

namespace drl {

template <class Map, class Preprocess, class Tracking, class Recovery = NoStage,
          class Global = NoStage, class MapUpdater = NoMapUpdate, class Observer = NoObserver,
          class Validator = EuclideanValidator>
class Localizer {
 public:
  using Vec = typename Map::Vec;
  using MapType = Map;
  using TrackingType = Tracking;
  using RecoveryType = Recovery;
  using GlobalType = Global;
  static constexpr bool kHasRecovery = !is_no_stage_v<Recovery>;
  static constexpr bool kHasGlobal = !is_no_stage_v<Global>;
  static constexpr bool kHasMapUpdate = !std::is_same_v<MapUpdater, NoMapUpdate>;

  LocalizerConfig config;
  Preprocess preprocess;
  Tracking tracking;
  [[no_unique_address]] Recovery recovery;
  [[no_unique_address]] Global global;
  [[no_unique_address]] MapUpdater map_updater;
  [[no_unique_address]] Observer observer;
  [[no_unique_address]] Validator validator;

  Localizer() = default;
  Localizer(Map map, Preprocess p, Tracking t, Recovery r = {}, LocalizerConfig c = {})
      : config(c),
        preprocess(std::move(p)),
        tracking(std::move(t)),
        recovery(std::move(r)),
        map_(std::move(map)) {
    prepareStages();
  }

  /// With a global stage (paper section 2.3): it runs when there is no pose and when tracking
  /// is lost, then tracking resumes from its result.
  Localizer(Map map, Preprocess p, Tracking t, Recovery r, Global g, LocalizerConfig c = {})
      : config(c),
        preprocess(std::move(p)),
        tracking(std::move(t)),
        recovery(std::move(r)),
        global(std::move(g)),
        map_(std::move(map)) {
    prepareStages();
  }

  void setMap(Map map) {
    map_ = std::move(map);
    prepareStages();
  }
  const Map& map() const { return map_; }

  /// Sets (or resets) the pose of the robot base in the map at `stamp`.
  void setPose(const Pose3& pose, double stamp) {
    if (!isFinite(pose) || !std::isfinite(stamp))
      throw Error("localizer: initial pose must be finite");
    pose_ = pose;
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
  const std::optional<Pose3>& pose() const { return pose_; }
  bool lost() const { return lost_; }

  /// One update: `cloud` in the robot base frame at `stamp`, `odometry` the base pose in the
  /// odometry frame at the same time (pass Identity every time to run without odometry).
  template <class Cloud>
  UpdateReport update(const Cloud& cloud, const Pose3& odometry, double stamp);

  /// Points of the last update after preprocessing (robot frame).
  const std::vector<Vec>& filteredCloud() const { return source_; }

  /// Every refined hypothesis of the last global-stage run, ranked (the report keeps the
  /// first GlobalReport::kMaxHypotheses of them).
  const HypothesisRanking& lastGlobalRanking() const { return ranking_; }

 private:
  using Clock = std::chrono::steady_clock;
  static double seconds(Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double>(b - a).count();
  }

  /// Stages that precompute per-map data (NDT cells, global-search grids) do it here, once.
  void prepareStages() {
    auto prepare = [this](auto& stage) {
      if constexpr (requires { stage.prepare(map_); }) stage.prepare(map_);
    };
    prepare(tracking);
    prepare(recovery);
    prepare(global);
  }

  template <class Registration>
  bool runStage(Stage stage, Registration& reg, const ValidationConfig& vc, const Pose3& guess,
                UpdateReport& report);
  bool runGlobal(UpdateReport& report);
  void accept(const UpdateReport& report, const Pose3& odometry, double stamp);

  /// Covariance = rmse^2 * information^-1 (Gauss-Newton approximation). Planar (x, y, yaw)
  /// is placed in the (x, y, z, roll, pitch, yaw) layout; 6 DoF is used as it is.
  static void fillCovariance(UpdateReport& report) {
    const double s2 = report.registration.rmse * report.registration.rmse;
    if constexpr (Vec::RowsAtCompileTime == 3) {
      const Eigen::Matrix<double, 6, 6>& info6 = report.registration.information;
      const Eigen::FullPivLU<Eigen::Matrix<double, 6, 6>> lu6(info6);
      report.covariance = lu6.isInvertible() ? Eigen::Matrix<double, 6, 6>(s2 * lu6.inverse())
                                             : Eigen::Matrix<double, 6, 6>::Zero();
      return;
    }
    const Eigen::Matrix3d info = report.registration.information.template topLeftCorner<3, 3>();
    const Eigen::FullPivLU<Eigen::Matrix3d> lu(info);
    const Eigen::Matrix3d cov =
        lu.isInvertible() ? Eigen::Matrix3d(s2 * lu.inverse()) : Eigen::Matrix3d::Zero();
    const int idx[3] = {0, 1, 5};
    report.covariance.setZero();
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) report.covariance(idx[a], idx[b]) = cov(a, b);
  }

  Map map_;
  std::optional<Pose3> pose_;           // last accepted pose
  std::optional<Pose3> last_odometry_;  // odometry at the last accepted pose
  std::optional<Pose3> prev_odometry_;  // odometry at the previous update
  double last_stamp_ = -INFINITY;
  double last_valid_stamp_ = -INFINITY;
  std::uint32_t failures_ = 0;
  bool lost_ = false;
  std::vector<Vec> source_;
  HypothesisRanking ranking_;
};

// ---------------------------------------------------------------------------------------------

template <class Map, class P, class T, class R, class G, class M, class O, class V>
template <class Registration>
bool Localizer<Map, P, T, R, G, M, O, V>::runStage(Stage stage, Registration& reg,
                                                   const ValidationConfig& vc, const Pose3& guess,
                                                   UpdateReport& report) {
  const auto t0 = Clock::now();
  report.registration = reg.align(map_, source_, guess);
  const auto t1 = Clock::now();
  report.validation = validator.validate(vc, report.registration, map_, source_, guess, pose_);
  const auto t2 = Clock::now();
  report.timings.registration += seconds(t0, t1);
  report.timings.validation += seconds(t1, t2);
  report.stage = stage;
  ++report.stages_run;
  return report.validation.accepted;
}

template <class Map, class P, class T, class R, class G, class M, class O, class V>
bool Localizer<Map, P, T, R, G, M, O, V>::runGlobal(UpdateReport& report) {
  if constexpr (kHasGlobal) {
    const auto t0 = Clock::now();
    // A stage that searches around the last accepted pose (re-acquisition after a tracking
    // loss) takes it as a third argument; a truly global one ignores it.
    const std::vector<PoseHypothesis> hypotheses = [&] {
      if constexpr (requires { global.estimate(map_, source_, pose_); }) {
        return global.estimate(map_, source_, pose_);
      } else {
        return global.estimate(map_, source_);
      }
    }();
    const auto t1 = Clock::now();
    report.timings.global += seconds(t0, t1);
    // Every hypothesis is refined and validated against its own starting pose (a global
    // result has no prior to stay close to), then ranked against its best distinct rival.
    std::vector<RefinedHypothesis> refined;
    refined.reserve(hypotheses.size());
    for (const PoseHypothesis& h : hypotheses) {
      RefinedHypothesis r;
      r.initial = h.pose;
      r.search_score = h.score;
      const auto a = Clock::now();
      if (kHasRecovery && config.global_refinement == Stage::Recovery) {
        if constexpr (kHasRecovery) r.registration = recovery.align(map_, source_, h.pose);
      } else {
        r.registration = tracking.align(map_, source_, h.pose);
      }
      const auto b = Clock::now();
      r.validation = validator.validate(config.global_validation, r.registration, map_, source_,
                                        h.pose, std::nullopt);
      report.timings.registration += seconds(a, b);
      report.timings.validation += seconds(b, Clock::now());
      ++report.stages_run;
      refined.push_back(std::move(r));
    }
    ranking_ = rankHypotheses(std::move(refined), config.global_ranking);

    GlobalReport& g = report.global;
    g.ran = true;
    g.searched = static_cast<std::uint32_t>(hypotheses.size());
    g.distinct = static_cast<std::uint32_t>(ranking_.hypotheses.size());
    g.validated = static_cast<std::uint32_t>(
        std::count_if(ranking_.hypotheses.begin(), ranking_.hypotheses.end(),
                      [](const RefinedHypothesis& h) { return h.validation.accepted; }));
    g.ambiguous = ranking_.ambiguous;
    g.best_over_rival = ranking_.best_over_rival;
    g.reported = static_cast<std::uint32_t>(
        std::min<std::size_t>(ranking_.hypotheses.size(), GlobalReport::kMaxHypotheses));
    for (std::uint32_t k = 0; k < g.reported; ++k) {
      const RefinedHypothesis& h = ranking_.hypotheses[k];
      g.hypotheses[k] = {h.registration.pose, h.search_score, h.score, h.over_rival,
                         h.validation.accepted};
    }
    report.stage = Stage::Global;
    // The report shows the best validated hypothesis even when it is not accepted (ambiguous),
    // so a user sees what was found; the status says whether it was accepted.
    if (ranking_.best) {
      report.registration = ranking_.hypotheses[*ranking_.best].registration;
      report.validation = ranking_.hypotheses[*ranking_.best].validation;
    } else if (!ranking_.hypotheses.empty()) {
      report.registration = ranking_.hypotheses.front().registration;
      report.validation = ranking_.hypotheses.front().validation;
    }
    return ranking_.accepted;
  } else {
    (void)report;
    return false;
  }
}

template <class Map, class P, class T, class R, class G, class M, class O, class V>
void Localizer<Map, P, T, R, G, M, O, V>::accept(const UpdateReport& report, const Pose3& odometry,
                                                 double stamp) {
  pose_ = orthonormalized(report.registration.pose);
  last_odometry_ = odometry;
  last_valid_stamp_ = stamp;
  failures_ = 0;
  lost_ = false;
}

template <class Map, class P, class T, class R, class G, class M, class O, class V>
template <class Cloud>
UpdateReport Localizer<Map, P, T, R, G, M, O, V>::update(const Cloud& cloud, const Pose3& odometry,
                                                         double stamp) {
  const auto start = Clock::now();
  UpdateReport report;
  report.stamp = stamp;
  report.points_in = static_cast<std::uint32_t>(cloudSize(cloud));
  report.consecutive_failures = failures_;
  auto finish = [&](Status s) {
    report.status = s;
    report.consecutive_failures = failures_;
    report.timings.total = seconds(start, Clock::now());
    observer.onUpdate(report);
    return report;
  };

  // Bad input is reported and ignored: the state does not change.
  if (!std::isfinite(stamp)) {
    report.input_flags |= kInputNonFiniteStamp;
    if (pose_) report.pose = report.guess = *pose_;
    return finish(pose_ ? Status::Rejected : Status::NotInitialized);
  }
  if (stamp < last_stamp_) {
    report.input_flags |= kInputTimeWentBackwards;
    if (pose_) report.pose = report.guess = *pose_;
    return finish(pose_ ? (lost_ ? Status::Lost : Status::Rejected) : Status::NotInitialized);
  }
  if (!isFinite(odometry)) {
    report.input_flags |= kInputNonFiniteOdometry;
    if (pose_) report.pose = report.guess = *pose_;
    return finish(pose_ ? (lost_ ? Status::Lost : Status::Rejected) : Status::NotInitialized);
  }

  const auto t_filter = Clock::now();
  preprocess.apply(cloud, source_);
  report.points_filtered = static_cast<std::uint32_t>(source_.size());
  report.timings.filtering = seconds(t_filter, Clock::now());

  // Guess: last accepted pose moved by the odometry since then (dead reckoning). A jump is
  // judged on the step since the previous update, not on the whole motion since the last
  // accepted pose: after a run of rejected updates the latter is long without being a jump.
  if (prev_odometry_) {
    const Pose3 step = prev_odometry_->inverse(Eigen::Isometry) * odometry;
    if (step.translation().norm() > config.escalation.max_odometry_translation ||
        rotationAngle(step.linear()) > config.escalation.max_odometry_rotation) {
      report.input_flags |= kInputOdometryJump;
      // The jump is not believed: the anchor moves with it, so the guess keeps the motion
      // before the jump and drops the jump (anchor' = odom * prev^-1 * anchor).
      if (last_odometry_)
        last_odometry_ = odometry * prev_odometry_->inverse(Eigen::Isometry) * *last_odometry_;
    }
  }
  prev_odometry_ = odometry;
  Pose3 guess = pose_.value_or(Pose3::Identity());
  if (pose_ && last_odometry_) {
    guess = *pose_ * (last_odometry_->inverse(Eigen::Isometry) * odometry);
  } else if (pose_) {
    last_odometry_ = odometry;
  }
  report.guess = guess;
  report.pose = guess;
  last_stamp_ = stamp;

  if (source_.empty()) report.input_flags |= kInputEmptyCloud;

  bool accepted = false;
  // Once lost, tracking is still tried (it accepts only small corrections of a pose that was
  // right), but a pipeline with a global stage skips recovery: its wide search from a stale
  // pose is how a kidnapped robot would lock onto a wrong place nearby.
  if (pose_) {
    accepted = runStage(Stage::Tracking, tracking, config.tracking_validation, guess, report);
    report.tracking_validation = report.validation;
    if (accepted) {
      report.pose = report.registration.pose;
      accept(report, odometry, stamp);
    }
    if constexpr (kHasRecovery) {
      const auto& e = config.escalation;
      if (!accepted && !(lost_ && kHasGlobal) && failures_ + 1 >= e.recovery_min_failures &&
          stamp - last_valid_stamp_ >= e.recovery_min_time_without_pose) {
        UpdateReport trial = report;
        if (runStage(Stage::Recovery, recovery, config.recovery_validation, guess, trial)) {
          report = trial;
          report.pose = report.registration.pose;
          accept(report, odometry, stamp);
          fillCovariance(report);
          return finish(Status::Recovered);
        }
        report.timings = trial.timings;
        report.stages_run = trial.stages_run;
      }
    }
    if (accepted) {
      fillCovariance(report);
      return finish(Status::Tracking);
    }
  }

  // Failure bookkeeping and the lost rule.
  if (pose_) {
    ++failures_;
    const auto& e = config.escalation;
    if (failures_ >= e.lost_after_failures || stamp - last_valid_stamp_ > e.lost_after_time)
      lost_ = true;
  }
  if constexpr (kHasGlobal) {
    if (!pose_ || lost_) {
      if (runGlobal(report)) {
        report.pose = report.registration.pose;
        accept(report, odometry, stamp);
        fillCovariance(report);
        return finish(Status::Relocalized);
      }
    }
  }
  if (!pose_) return finish(Status::NotInitialized);
  return finish(lost_ ? Status::Lost : Status::Rejected);
}

}  // namespace drl
