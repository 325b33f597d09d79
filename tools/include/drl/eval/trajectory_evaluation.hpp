#pragma once
// Evaluation of an estimated trajectory against a ground truth, as in the DRL paper (Costa et
// al., "Robust 3/6 DoF self-localization system with selective map update for mobile robot
// platforms", Robotics and Autonomous Systems 2016, Section 5): every estimate is compared with
// the ground truth at the estimate's own time; 3 DoF errors are the xy Euclidean distance and
// the absolute shortest yaw difference, reported as mean and standard deviation.
//
// Conventions (docs/evaluation.md has the full description):
// - ground truth is brought into the map frame as  pose_in_map = T_corr^-1 * pose_gt ;
// - an estimate stamped t is compared with the ground truth interpolated at t + gt_time_offset
//   (linear in translation, slerp in rotation, between the two bracketing samples);
// - estimates outside the ground-truth time span, or between two ground-truth samples further
//   apart than max_gt_gap, are not scored (they are counted, by reason);
// - with align, the corrected ground truth is further mapped by the rigid transform A that best
//   fits its positions onto the estimated ones (pose = A * T_corr^-1 * pose_gt), and with
//   search_time_offset > 0 the offset is searched as well, minimising the translation RMSE.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "drl/core/error.hpp"
#include "drl/core/pose.hpp"
#include "drl/eval/rigid_alignment.hpp"
#include "drl/eval/statistics.hpp"
#include "drl/replay/tum_trajectory.hpp"

namespace drl::eval {

enum class ErrorMode {
  Planar3Dof,  ///< xy distance and |shortest yaw difference| (ground robots, as in the paper)
  Full6Dof,    ///< 3D distance and the angle of R_gt^T * R_est
};

struct EvaluationOptions {
  /// T_corr: the ground truth is mapped as pose_in_map = T_corr^-1 * pose_gt.
  Pose3 gt_correction = Pose3::Identity();
  /// S: an estimate stamped t is compared with the ground truth interpolated at t + S.
  double gt_time_offset = 0.0;
  /// Estimates between two ground-truth samples further apart than this (s) are not scored:
  /// interpolating across a tracking dropout would invent a ground truth.
  double max_gt_gap = 0.5;
  ErrorMode mode = ErrorMode::Planar3Dof;
  /// Fit the rigid transform ground truth -> estimate (SE(2) in 3 DoF mode, SE(3) in 6 DoF).
  bool align = false;
  /// > 0: search the time offset in [gt_time_offset - this, gt_time_offset + this].
  double search_time_offset = 0.0;
  /// Number of sensor updates offered to the localizer, for the coverage figure.
  std::optional<std::size_t> sensor_updates;
};

struct PoseError {
  double stamp = 0.0;        ///< estimate stamp (s)
  double translation = 0.0;  ///< m
  double rotation = 0.0;     ///< rad, in [0, pi]
  Pose3 estimate = Pose3::Identity();
  Pose3 ground_truth = Pose3::Identity();  ///< interpolated, corrected (and aligned) ground truth
};

struct EvaluationResult {
  std::vector<PoseError> errors;  ///< one per scored estimate, in input order
  ErrorStatistics translation;    ///< m
  ErrorStatistics rotation;       ///< rad
  std::size_t estimates = 0;      ///< poses in the estimated trajectory
  std::size_t scored = 0;
  std::size_t outside_span = 0;   ///< not scored: outside the ground-truth time span
  std::size_t gap_too_large = 0;  ///< not scored: bracketing ground-truth samples too far apart
  /// A, applied after the correction: pose = A * T_corr^-1 * pose_gt (identity without align).
  Pose3 alignment = Pose3::Identity();
  double time_offset = 0.0;  ///< offset used (the searched one when searching)
  std::optional<std::size_t> sensor_updates;
  /// estimates / sensor_updates: every produced pose counts, scored or not, because coverage
  /// measures how often the localizer delivered a pose, not how often it could be checked.
  std::optional<double> coverage;

  std::size_t notScored() const { return outside_span + gap_too_large; }
};

enum class LookupStatus { Ok, OutsideSpan, GapTooLarge };

struct GroundTruthLookup {
  LookupStatus status = LookupStatus::OutsideSpan;
  Pose3 pose = Pose3::Identity();
};

/// Ground truth at time t from a trajectory sorted by stamp: a sample's own pose at its exact
/// stamp, otherwise the interpolation of the two bracketing samples (linear + slerp).
inline GroundTruthLookup lookupAt(const Trajectory& sorted, double t, double max_gap) {
  GroundTruthLookup out;
  if (sorted.empty() || !std::isfinite(t)) return out;
  // Stamps built as t + offset carry rounding noise: accept the ends within a nanosecond.
  constexpr double kEndTolerance = 1e-9;
  if (t < sorted.front().stamp - kEndTolerance || t > sorted.back().stamp + kEndTolerance) {
    return out;
  }
  t = std::clamp(t, sorted.front().stamp, sorted.back().stamp);
  const auto it = std::lower_bound(sorted.begin(), sorted.end(), t,
                                   [](const StampedPose& p, double v) { return p.stamp < v; });
  if (it->stamp == t) {
    out.status = LookupStatus::Ok;
    out.pose = it->pose;
    return out;
  }
  const StampedPose& a = *(it - 1);
  const StampedPose& b = *it;
  const double gap = b.stamp - a.stamp;
  if (gap > max_gap) {
    out.status = LookupStatus::GapTooLarge;
    return out;
  }
  out.status = LookupStatus::Ok;
  out.pose = interpolate(a.pose, b.pose, (t - a.stamp) / gap);
  return out;
}

/// lookupAt without the reason: nullopt when the ground truth at t is not available.
inline std::optional<Pose3> interpolateAt(const Trajectory& sorted, double t, double max_gap) {
  const GroundTruthLookup r = lookupAt(sorted, t, max_gap);
  if (r.status != LookupStatus::Ok) return std::nullopt;
  return r.pose;
}

/// Stable sort by stamp (ground-truth files are not guaranteed to be ordered).
inline Trajectory sortedByStamp(Trajectory t) {
  std::stable_sort(t.begin(), t.end(),
                   [](const StampedPose& a, const StampedPose& b) { return a.stamp < b.stamp; });
  return t;
}

/// Parses "x y yaw" (planar) or "x y z roll pitch yaw" (metres, radians; spaces or commas).
inline Pose3 parsePose(const std::string& text) {
  std::string s = text;
  std::replace(s.begin(), s.end(), ',', ' ');
  std::istringstream in(s);
  std::vector<double> v;
  std::string token;
  while (in >> token) {
    std::size_t used = 0;
    double value = 0.0;
    try {
      value = std::stod(token, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != token.size() || !std::isfinite(value)) {
      throw Error("pose '" + text + "': '" + token + "' is not a number");
    }
    v.push_back(value);
  }
  if (v.size() == 3) return makePose3(v[0], v[1], 0.0, 0.0, 0.0, v[2]);
  if (v.size() == 6) return makePose3(v[0], v[1], v[2], v[3], v[4], v[5]);
  throw Error("pose '" + text + "': expected 'x y yaw' or 'x y z roll pitch yaw', got " +
              std::to_string(v.size()) + " numbers");
}

/// Translation (m) and rotation (rad) error of one estimate against its ground truth.
inline PoseError poseError(double stamp, const Pose3& estimate, const Pose3& ground_truth,
                           ErrorMode mode) {
  PoseError e;
  e.stamp = stamp;
  e.estimate = estimate;
  e.ground_truth = ground_truth;
  const Eigen::Vector3d d = estimate.translation() - ground_truth.translation();
  if (mode == ErrorMode::Planar3Dof) {
    e.translation = d.head<2>().norm();
    e.rotation = std::abs(normalizeAngle(yawOf(estimate) - yawOf(ground_truth)));
  } else {
    e.translation = d.norm();
    e.rotation = rotationAngle(ground_truth.linear().transpose() * estimate.linear());
  }
  return e;
}

namespace detail {

/// Estimates paired with their ground truth for one time offset.
struct Association {
  std::vector<std::size_t> estimate_index;
  std::vector<Pose3> ground_truth;
  std::size_t outside_span = 0;
  std::size_t gap_too_large = 0;
};

inline Association associate(const Trajectory& estimate, const Trajectory& gt_sorted, double offset,
                             double max_gap) {
  Association a;
  for (std::size_t i = 0; i < estimate.size(); ++i) {
    const GroundTruthLookup r = lookupAt(gt_sorted, estimate[i].stamp + offset, max_gap);
    if (r.status == LookupStatus::Ok) {
      a.estimate_index.push_back(i);
      a.ground_truth.push_back(r.pose);
    } else if (r.status == LookupStatus::GapTooLarge) {
      ++a.gap_too_large;
    } else {
      ++a.outside_span;
    }
  }
  return a;
}

/// A with estimate ≈ A * ground truth, over the associated positions.
inline Pose3 fitAlignment(const Trajectory& estimate, const Association& a, ErrorMode mode) {
  std::vector<Eigen::Vector3d> src;
  std::vector<Eigen::Vector3d> dst;
  src.reserve(a.ground_truth.size());
  dst.reserve(a.ground_truth.size());
  for (std::size_t k = 0; k < a.ground_truth.size(); ++k) {
    src.push_back(a.ground_truth[k].translation());
    dst.push_back(estimate[a.estimate_index[k]].pose.translation());
  }
  return mode == ErrorMode::Planar3Dof ? alignRigidPlanar(src, dst) : alignRigid3d(src, dst);
}

inline double translationRmse(const Trajectory& estimate, const Association& a,
                              const Pose3& alignment, ErrorMode mode) {
  double sum = 0.0;
  for (std::size_t k = 0; k < a.ground_truth.size(); ++k) {
    const Eigen::Vector3d d = estimate[a.estimate_index[k]].pose.translation() -
                              alignment * a.ground_truth[k].translation();
    sum += mode == ErrorMode::Planar3Dof ? d.head<2>().squaredNorm() : d.squaredNorm();
  }
  return std::sqrt(sum / static_cast<double>(a.ground_truth.size()));
}

inline std::size_t minimumForAlignment(ErrorMode mode) {
  return mode == ErrorMode::Planar3Dof ? 2 : 3;
}

/// Searches the offset in [centre - range, centre + range] minimising the translation RMSE
/// (after alignment when align is set): a coarse grid, because the cost has a local minimum per
/// loop of a repetitive path, then a golden-section refinement (Kiefer 1953) in the best cell.
inline double searchTimeOffset(const Trajectory& estimate, const Trajectory& gt_sorted,
                               const EvaluationOptions& options) {
  const double centre = options.gt_time_offset;
  const double range = options.search_time_offset;
  // Grid step of at most 10 ms and range/100, but never more than 10000 cells.
  const double step = std::max(std::min(range / 100.0, 0.01), range / 5000.0);
  const int cells = static_cast<int>(std::ceil(range / step));

  std::vector<double> grid;
  std::vector<std::size_t> counts;
  for (int k = -cells; k <= cells; ++k) {
    const double s = centre + std::clamp(k * step, -range, range);
    grid.push_back(s);
    counts.push_back(associate(estimate, gt_sorted, s, options.max_gt_gap).ground_truth.size());
  }
  // An offset that keeps only a sliver of the trajectory can fit that sliver perfectly: only
  // offsets keeping at least half of the best achievable overlap compete.
  const std::size_t best_count = *std::max_element(counts.begin(), counts.end());
  const std::size_t min_count = std::max<std::size_t>(
      options.align ? minimumForAlignment(options.mode) : 1, (best_count + 1) / 2);

  const auto cost = [&](double s) {
    const Association a = associate(estimate, gt_sorted, s, options.max_gt_gap);
    if (a.ground_truth.size() < min_count) return std::numeric_limits<double>::infinity();
    try {
      const Pose3 align =
          options.align ? fitAlignment(estimate, a, options.mode) : Pose3::Identity();
      return translationRmse(estimate, a, align, options.mode);
    } catch (const Error&) {
      return std::numeric_limits<double>::infinity();
    }
  };

  double best = centre;
  double best_cost = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < grid.size(); ++k) {
    if (counts[k] < min_count) continue;
    const double c = cost(grid[k]);
    if (c < best_cost) {
      best_cost = c;
      best = grid[k];
    }
  }
  if (!std::isfinite(best_cost)) {
    throw Error("time-offset search: no offset in [" + std::to_string(centre - range) + ", " +
                std::to_string(centre + range) + "] s gives enough associated poses");
  }

  double lo = std::max(best - step, centre - range);
  double hi = std::min(best + step, centre + range);
  const double inv_phi = (std::sqrt(5.0) - 1.0) / 2.0;
  double x1 = hi - inv_phi * (hi - lo);
  double x2 = lo + inv_phi * (hi - lo);
  double f1 = cost(x1);
  double f2 = cost(x2);
  while (hi - lo > 1e-6) {
    if (f1 < f2) {
      hi = x2;
      x2 = x1;
      f2 = f1;
      x1 = hi - inv_phi * (hi - lo);
      f1 = cost(x1);
    } else {
      lo = x1;
      x1 = x2;
      f1 = f2;
      x2 = lo + inv_phi * (hi - lo);
      f2 = cost(x2);
    }
  }
  const double refined = 0.5 * (lo + hi);
  return cost(refined) <= best_cost ? refined : best;
}

inline std::string span(const Trajectory& t) {
  if (t.empty()) return "[]";
  const auto [lo, hi] = std::minmax_element(
      t.begin(), t.end(),
      [](const StampedPose& a, const StampedPose& b) { return a.stamp < b.stamp; });
  std::ostringstream s;
  s.precision(15);
  s << "[" << lo->stamp << ", " << hi->stamp << "] s";
  return s.str();
}

}  // namespace detail

/// Compares the estimate with the ground truth; throws drl::Error on empty trajectories, on no
/// overlap in time, and when an alignment is requested but undetermined.
inline EvaluationResult evaluate(const Trajectory& estimate, const Trajectory& ground_truth,
                                 const EvaluationOptions& options) {
  if (estimate.empty()) throw Error("the estimated trajectory is empty");
  if (ground_truth.empty()) throw Error("the ground-truth trajectory is empty");
  if (!(options.max_gt_gap > 0.0)) throw Error("max_gt_gap must be positive");
  if (!(options.search_time_offset >= 0.0)) throw Error("search_time_offset must be >= 0");
  if (options.sensor_updates && *options.sensor_updates == 0) {
    throw Error("sensor_updates must be positive");
  }

  Trajectory gt = sortedByStamp(ground_truth);
  const Pose3 correction_inv = options.gt_correction.inverse();
  for (StampedPose& p : gt) p.pose = correction_inv * p.pose;

  EvaluationResult result;
  result.estimates = estimate.size();
  result.sensor_updates = options.sensor_updates;
  if (options.sensor_updates) {
    result.coverage =
        static_cast<double>(estimate.size()) / static_cast<double>(*options.sensor_updates);
  }
  result.time_offset = options.search_time_offset > 0.0
                           ? detail::searchTimeOffset(estimate, gt, options)
                           : options.gt_time_offset;

  const detail::Association a =
      detail::associate(estimate, gt, result.time_offset, options.max_gt_gap);
  result.outside_span = a.outside_span;
  result.gap_too_large = a.gap_too_large;
  result.scored = a.ground_truth.size();
  if (result.scored == 0) {
    std::ostringstream s;
    s.precision(15);
    s << "no estimate overlaps the ground truth in time: estimates span " << detail::span(estimate)
      << ", ground truth spans " << detail::span(gt) << ", ground-truth time offset "
      << result.time_offset << " s";
    if (a.gap_too_large > 0) {
      s << " (" << a.gap_too_large << " estimates fall in ground-truth gaps longer than "
        << options.max_gt_gap << " s)";
    }
    throw Error(s.str());
  }
  if (options.align) result.alignment = detail::fitAlignment(estimate, a, options.mode);

  std::vector<double> trans;
  std::vector<double> rot;
  result.errors.reserve(result.scored);
  for (std::size_t k = 0; k < a.ground_truth.size(); ++k) {
    const StampedPose& e = estimate[a.estimate_index[k]];
    result.errors.push_back(
        poseError(e.stamp, e.pose, result.alignment * a.ground_truth[k], options.mode));
    trans.push_back(result.errors.back().translation);
    rot.push_back(result.errors.back().rotation);
  }
  result.translation = statistics(std::move(trans));
  result.rotation = statistics(std::move(rot));
  return result;
}

/// The ground truth as it was compared: mapped into the estimate's frame
/// (pose = A * T_corr^-1 * pose_gt) and re-stamped on the estimate's clock (t_gt - offset), e.g.
/// for plotting it next to the estimate.
inline Trajectory groundTruthInEstimateFrame(const Trajectory& ground_truth,
                                             const EvaluationOptions& options,
                                             const EvaluationResult& result) {
  Trajectory out = sortedByStamp(ground_truth);
  const Pose3 m = result.alignment * options.gt_correction.inverse();
  for (StampedPose& p : out) {
    p.stamp -= result.time_offset;
    p.pose = m * p.pose;
  }
  return out;
}

}  // namespace drl::eval
