#pragma once
// The outcome of validating one pose estimate: DRL's registration metrics (paper section 2.5)
// and which thresholds, if any, rejected it.

#include <cstdint>
#include <string>

namespace drl {

enum RejectReason : std::uint32_t {
  kRejectNone = 0,
  kRejectRegistrationFailed = 1u << 0,       // registration produced no usable pose
  kRejectTooFewPoints = 1u << 1,             // sensor cloud below the minimum size
  kRejectInlierRatio = 1u << 2,              // too few sensor points near the map
  kRejectInlierRmse = 1u << 3,               // inliers too far from the map on average
  kRejectInlierAngularCoverage = 1u << 4,    // inliers concentrated in few directions
  kRejectOutlierAngularDominance = 1u << 5,  // outliers dominate too many directions
  kRejectCorrectionFromGuess = 1u << 6,      // moved too far from the odometry guess
  kRejectCorrectionFromLastPose = 1u << 7,   // moved too far from the last accepted pose
  kRejectNonFinite = 1u << 8,                // non-finite pose
  kRejectFreeSpace = 1u << 9,                // too many beams see through the map
  kRejectMirroredScan = 1u << 10,            // the scan mirrored fits the map as well or better
};

inline std::string rejectReasonsToString(std::uint32_t reasons) {
  if (reasons == kRejectNone) return "none";
  static const char* names[] = {"registration_failed",
                                "too_few_points",
                                "inlier_ratio",
                                "inlier_rmse",
                                "inlier_angular_coverage",
                                "outlier_angular_dominance",
                                "correction_from_guess",
                                "correction_from_last_pose",
                                "non_finite",
                                "free_space",
                                "mirrored_scan"};
  std::string out;
  for (int b = 0; b < 11; ++b) {
    if (reasons & (1u << b)) {
      if (!out.empty()) out += '|';
      out += names[b];
    }
  }
  return out;
}

struct Validation {
  bool accepted = false;
  std::uint32_t reasons = kRejectNone;
  std::uint32_t points = 0;
  std::uint32_t inliers = 0;
  double inlier_ratio = 0.0;                // inliers / points
  double inlier_rmse = 0.0;                 // m
  double inlier_angular_coverage = 0.0;     // fraction of sectors around the robot with inliers
  double outlier_angular_dominance = 0.0;   // fraction of non-empty sectors where outliers dominate
  double correction_translation = 0.0;      // |guess^-1 * pose| translation (m)
  double correction_rotation = 0.0;         // ... rotation (rad)
  double from_last_translation = 0.0;       // |last^-1 * pose| (m), 0 when no last pose
  double from_last_rotation = 0.0;          // rad
  std::uint32_t free_space_beams = 0;       // beams checked for free-space consistency
  std::uint32_t free_space_crossings = 0;   // ... that pass a map point before their end
  std::uint32_t free_space_violations = 0;  // ... of them into space off the map
  double free_space_crossing_ratio = 0.0;   // crossings / beams (0 when none checked)
  double free_space_violation_ratio = 0.0;  // violations / beams (0 when none checked)
};

}  // namespace drl
