#pragma once
// The tally of a tracking run against ground truth, shared by the tests that drive a localizer
// through a simulated world: updates, accepted ones, and the position errors of those.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <drl/core/pose.hpp>
#include <drl/pipeline/update_report.hpp>
#include <optional>

namespace drl::test {

struct PoseErrorTally {
  int scans = 0, accepted = 0;
  double error_sum = 0.0, max_error = 0.0;  // m, accepted poses against the truth

  /// Counts one update; the position error (m) of an accepted one, nothing for a rejection.
  std::optional<double> add(const UpdateReport& report, const Eigen::Vector2d& true_position) {
    ++scans;
    if (!report.accepted()) return std::nullopt;
    ++accepted;
    const double e = (toPose2(report.pose).translation() - true_position).norm();
    error_sum += e;
    max_error = std::max(max_error, e);
    return e;
  }

  /// The mean position error of the accepted updates; infinite when none was accepted.
  double meanError() const { return accepted ? error_sum / accepted : INFINITY; }
};

}  // namespace drl::test
