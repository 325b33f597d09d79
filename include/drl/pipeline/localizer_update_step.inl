// Localizer::update, one pass of the pipeline (paper section 2, Figure 1): input checks,
// preprocessing, the odometry guess, tracking, gated recovery (section 2.5), the global stage
// when there is no pose or tracking is lost (section 2.3), then the report and the throttled
// map update (section 2.6). Included by drl/pipeline/localizer.hpp after the class (an .inl,
// not a header: it is a part of that file, kept apart so that each file holds one step of the
// pipeline).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>

namespace drl {

template <class P>
template <class Cloud>
UpdateReport Localizer<P>::update(const Cloud& cloud, const Pose3& odometry, double stamp) {
  static_assert(checkUpdateInput<Cloud, PreprocessorType, ValidatorType, MapType>());
  const auto start = Clock::now();
  UpdateReport report;
  report.stamp = stamp;
  report.points_in = static_cast<std::uint32_t>(cloudSize(cloud));
  report.consecutive_failures = failures_;
  auto finish = [&](Status s) {
    report.status = s;
    report.consecutive_failures = failures_;
    if constexpr (kHasMapUpdate)
      if (report.accepted()) updateMap(report);
    report.timings.total = seconds(start, Clock::now());
    // The budget learns from updates that only tracked (recovery is bounded by its ICP's
    // max_iterations / max_time); the throttled map update is not a per-update cost.
    if (report.point_budget > 0 && report.stage == Stage::Tracking && report.stages_run == 1)
      budget_.observe(config.time_budget, report.timings.total - report.timings.map_update,
                      report.points_filtered);
    reportInMapFrame(report);
    observer.onUpdate(report);
    return report;
  };

  // A clock reset: the timeline restarts at this stamp with the pose kept (the odometry's
  // continuity is judged by the jump check below, as at any update).
  const auto& esc = config.escalation;
  if (std::isfinite(stamp) && stamp < last_stamp_ - esc.max_time_backwards) {
    report.input_flags |= kInputClockReset;
    last_stamp_ = stamp;
    last_valid_stamp_ = stamp;
  }
  // Bad input is reported and ignored: the state does not change.
  const std::uint32_t bad = !std::isfinite(stamp) ? kInputNonFiniteStamp
                            : stamp < last_stamp_ ? kInputTimeWentBackwards
                            : !isFinite(odometry) ? kInputNonFiniteOdometry
                                                  : kInputOk;
  if (bad != kInputOk) {
    report.input_flags |= bad;
    if (pose_) report.pose = report.guess = *pose_;
    const bool lost = lost_ && bad != kInputNonFiniteStamp;
    return finish(pose_ ? (lost ? Status::Lost : Status::Rejected) : Status::NotInitialized);
  }

  const auto t_filter = Clock::now();
  if (config.time_budget.active()) report.point_budget = applyTimeBudget();
  preprocess.apply(cloud, source_);
  report.points_filtered = static_cast<std::uint32_t>(source_.size());
  report.timings.filtering = seconds(t_filter, Clock::now());
  // Validators that check the beams' free space (EuclideanValidator) need their origin.
  if constexpr (requires { validator.setSensorOrigin(Eigen::Vector3d{}); })
    validator.setSensorOrigin(sensorInBase());

  // Guess: last accepted pose moved by the odometry since then (dead reckoning). A jump is
  // judged on the step since the previous update, not on the whole motion since the last
  // accepted pose: after a run of rejected updates the latter is long without being a jump.
  if (prev_odometry_) {
    const Pose3 step = prev_odometry_->inverse(Eigen::Isometry) * odometry;
    const double elapsed = std::isfinite(last_stamp_) ? stamp - last_stamp_ : 0.0;
    const double moved = step.translation().norm(), turned = rotationAngle(step.linear());
    if ((moved > esc.max_odometry_translation && moved > esc.max_odometry_speed * elapsed) ||
        (turned > esc.max_odometry_rotation && turned > esc.max_odometry_angular_speed * elapsed)) {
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
    accepted =
        runStage(Stage::Tracking, tracking, config.tracking_validation, guess, cloud, report);
    report.tracking_validation = report.validation;
    if (accepted) {
      report.pose = report.registration.pose;
      accept(report, odometry, stamp);
    }
    if constexpr (kHasRecovery) {
      if (!accepted && !(lost_ && kHasGlobal) && failures_ + 1 >= esc.recovery_min_failures &&
          stamp - last_valid_stamp_ >= esc.recovery_min_time_without_pose) {
        UpdateReport trial = report;
        if (runStage(Stage::Recovery, recovery, config.recovery_validation, guess, cloud, trial) &&
            beatsMirroredScan(guess, cloud, trial)) {
          report = trial;
          report.pose = report.registration.pose;
          accept(report, odometry, stamp);
          fillCovariance(report);
          return finish(Status::Recovered);
        }
        report.timings = trial.timings;
        report.stages_run = trial.stages_run;
        report.validation.reasons |= trial.validation.reasons & kRejectMirroredScan;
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
    if (failures_ >= esc.lost_after_failures || stamp - last_valid_stamp_ > esc.lost_after_time)
      lost_ = true;
  }
  if constexpr (kHasGlobal) {
    if (!pose_ || lost_) {
      if (runGlobal(cloud, report)) {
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
