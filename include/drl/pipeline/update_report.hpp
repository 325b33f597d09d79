#pragma once
// The report of one localization update: a value type with fixed-size storage only, so
// producing one per scan never allocates.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <limits>

#include "drl/core/enum_names.hpp"
#include "drl/core/pose.hpp"
#include "drl/pipeline/stage.hpp"
#include "drl/registration/registration_result.hpp"
#include "drl/validation/validation.hpp"

namespace drl {

enum class Status : std::uint8_t {
  Tracking,        // accepted from the tracking stage
  Recovered,       // tracking rejected, accepted from the recovery stage
  Relocalized,     // accepted from the global stage
  Rejected,        // no stage produced an acceptable pose; pose = odometry prediction
  Lost,            // too many failures or too long without a valid pose
  NotInitialized,  // no pose yet and no global stage to find one
};

inline constexpr EnumName<Status> kStatusNames[] = {{Status::Tracking, "tracking"},
                                                    {Status::Recovered, "recovered"},
                                                    {Status::Relocalized, "relocalized"},
                                                    {Status::Rejected, "rejected"},
                                                    {Status::Lost, "lost"},
                                                    {Status::NotInitialized, "not_initialized"}};

inline const char* toString(Status s) { return enumName(s, kStatusNames, "unknown"); }

enum InputFlag : std::uint32_t {
  kInputOk = 0,
  kInputTimeWentBackwards = 1u << 0,  // stamp older than the previous update: ignored
  kInputNonFiniteOdometry = 1u << 1,  // odometry pose not finite: ignored
  kInputOdometryJump = 1u << 2,       // odometry moved implausibly far: its delta was dropped
  kInputEmptyCloud = 1u << 3,         // no valid point after preprocessing
  kInputNonFiniteStamp = 1u << 4,
  // stamp older than the previous update by more than escalation.max_time_backwards: the clock
  // was reset (a bag played again, a simulator restarted); the pose is kept, the clock restarts
  kInputClockReset = 1u << 5,
};

struct StageTimings {  // seconds
  double filtering = 0.0;
  double normals = 0.0;
  double registration = 0.0;
  double validation = 0.0;
  double global = 0.0;
  double map_update = 0.0;
  double total = 0.0;
};

/// One refined global hypothesis as the report keeps it (fixed size: no allocation).
struct ReportedHypothesis {
  Pose3 pose = Pose3::Identity();  // refined pose
  double search_score = 0.0;       // the global search's score of its starting pose
  double score = 0.0;              // ranking score (inlier ratio of the refined pose)
  double over_rival = std::numeric_limits<double>::infinity();  // score / best distinct rival
  bool validated = false;
};

/// What the global stage found in this update (paper section 2.3, plus the rival check of
/// drl/global/hypothesis_ranking.hpp). `ran` is false when it did not run.
struct GlobalReport {
  static constexpr std::size_t kMaxHypotheses = 8;
  bool ran = false;
  std::uint32_t searched = 0;  // hypotheses returned by the search
  std::uint32_t distinct = 0;  // distinct refined hypotheses (duplicates merged)
  std::uint32_t validated = 0;
  /// A validated best exists but a distinct rival scores alike: no pose was accepted.
  bool ambiguous = false;
  double best_over_rival = std::numeric_limits<double>::infinity();
  /// The best score over the mirrored scan's best (LocalizerConfig::min_ratio_over_mirrored;
  /// +inf when not checked). Below that ratio the result is ambiguous and mirrored_rival says
  /// why: the scan fits the map as well or better mirrored (a laser mounted or configured
  /// mirrored, or a mirror-symmetric place).
  double best_over_mirrored = std::numeric_limits<double>::infinity();
  bool mirrored_rival = false;
  /// The best distinct refined hypotheses, best first (up to kMaxHypotheses of `distinct`).
  std::array<ReportedHypothesis, kMaxHypotheses> hypotheses{};
  std::uint32_t reported = 0;
};

struct UpdateReport {
  double stamp = 0.0;
  Pose3 pose = Pose3::Identity();   // robot base in the map (accepted, or the prediction)
  Pose3 guess = Pose3::Identity();  // odometry-based prediction the stages started from
  Status status = Status::NotInitialized;
  Stage stage = Stage::None;  // stage whose result is reported
  std::uint32_t input_flags = kInputOk;
  std::uint32_t points_in = 0;        // points given to update()
  std::uint32_t points_filtered = 0;  // after preprocessing (used by registration)
  /// The sample size the time budget chose for this update (0: no budget, the
  /// preprocessing's max_points).
  std::uint32_t point_budget = 0;
  RegistrationResult registration;  // of the reported stage
  Validation validation;            // of the reported stage
  Validation tracking_validation;   // of the tracking stage, when it ran
  int stages_run = 0;
  std::uint32_t consecutive_failures = 0;
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();  // x y z r p y
  StageTimings timings;
  GlobalReport global;       // filled when the global stage ran
  bool map_updated = false;  // the MapUpdater changed the map after this update's pose

  bool accepted() const {
    return status == Status::Tracking || status == Status::Recovered ||
           status == Status::Relocalized;
  }
  /// The global stage ran and found distinct poses that explain the scan alike.
  bool ambiguous() const { return global.ran && global.ambiguous; }
};

}  // namespace drl
