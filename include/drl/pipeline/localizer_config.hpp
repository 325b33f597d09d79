#pragma once
// Parameters of the Localizer's escalation and of each stage's validation (paper section 2.5).

#include <cstdint>

#include "drl/core/pose.hpp"
#include "drl/global/hypothesis_ranking_config.hpp"
#include "drl/mapping/map_update_config.hpp"
#include "drl/pipeline/stage.hpp"
#include "drl/pipeline/update_time_budget.hpp"
#include "drl/validation/validation_config.hpp"

namespace drl {

/// DRL's escalation rules (paper section 2.5).
struct EscalationConfig {
  /// Recovery runs after a tracking rejection once at least this many consecutive updates
  /// failed (1 = right away) and at least this long passed since the last valid pose.
  std::uint32_t recovery_min_failures = 1;
  double recovery_min_time_without_pose = 0.0;  // s
  /// Lost after this many consecutive failures, or this long without a valid pose (checked
  /// on failures only). Lost hands over to the global stage (tracking is still tried first,
  /// recovery is not), so it may come early: a kidnapped robot must be found within seconds,
  /// and 10 failures are 1.25 s of an 8 Hz laser, 0.33 s of a 30 Hz camera.
  std::uint32_t lost_after_failures = 10;
  double lost_after_time = 2.0;  // s
  /// An odometry delta beyond these (per update) is treated as a jump and not trusted: the
  /// stages then start from the last pose instead. After a gap in the input (a sensor that
  /// dropped out for seconds) the robot may have driven further: a delta is a jump only when it
  /// is also faster than the speeds below over the time since the previous update.
  double max_odometry_translation = 1.0;  // m
  double max_odometry_rotation = radians(90.0);
  double max_odometry_speed = 3.0;                     // m/s
  double max_odometry_angular_speed = radians(180.0);  // rad/s
  /// An update older than the previous one by up to this is out of order and ignored
  /// (kInputTimeWentBackwards); by more, the clock was reset (kInputClockReset: a bag played
  /// again, a simulator restarted, a time source switched): the pose is kept and the clock
  /// restarts there, instead of ignoring every update until the old time comes round again.
  double max_time_backwards = 1.0;  // s
};

struct LocalizerConfig {
  EscalationConfig escalation;
  // Tracking corrects odometry drift between two scans: centimetres, a few degrees. A larger
  // correction means the registration slid into another minimum (the wrong poses that score
  // well are slides along walls), which recovery, with its stricter fit checks, must confirm.
  ValidationConfig tracking_validation{.max_correction_translation = 0.2,
                                       .max_correction_rotation = radians(10.0)};
  ValidationConfig recovery_validation{.min_inlier_ratio = 0.6,
                                       .max_inlier_rmse = 0.03,
                                       .max_correction_translation = 3.0,
                                       .max_correction_rotation = radians(90.0)};
  ValidationConfig global_validation{
      .min_inlier_ratio = 0.6, .max_correction_translation = 1e9, .max_correction_rotation = 1e9};
  /// Which registration refines the global stage's hypotheses. The tracking registration is
  /// the precise one and the searches put their hypotheses within its reach (a lattice cell
  /// and angle step for branch and bound, a RANSAC inlier distance for features); the
  /// recovery registration's wider reach lets distinct hypotheses slide onto the same pose.
  Stage global_refinement = Stage::Tracking;
  /// Accept a global result only with a clear margin over its best distinct rival.
  HypothesisRankingConfig global_ranking;
  /// The scan mirrored as a rival (3 DoF pipelines): before a global or recovery result is
  /// accepted, the scan mirrored (y -> -y in the robot frame) is registered too, by the same
  /// global search or from the same guess, and the result is refused (reject reason
  /// mirrored_scan) when its inlier ratio is below this many times the mirrored scan's best
  /// (0: off). A laser mounted or configured mirrored (upside down, the transforms saying
  /// otherwise) fits the map somewhere as given, but better mirrored, at the true pose, and
  /// every inlier check passes on the wrong pose. Measured on Jarvis (docs/reliability.md):
  /// the mirrored laser's global results score 0.76 - 0.92 of the mirrored scan's best, the
  /// right laser's 1.23. Costs one more search or registration, only when a result is about to
  /// be accepted; tracking, which follows an accepted pose, is not checked.
  double min_ratio_over_mirrored = 1.0;
  /// How often an accepted pose updates the map (the MapUpdater policy; paper section 2.6).
  MapUpdateThrottle map_update;
  /// A time per update the sample size adapts to (preprocessing.max_update_time).
  UpdateTimeBudgetConfig time_budget;
  /// The reported covariance is rmse^2 * information^-1 times this factor (covariance.inflation,
  /// drl/pipeline/covariance.hpp): the registration's residuals are not independent, so the
  /// plain Gauss-Newton covariance is too small. The defaults of the 3 DoF and 6 DoF pipelines
  /// are measured against ground truth (docs/reliability.md, "Covariance").
  double covariance_inflation = 1.0;
};

}  // namespace drl
