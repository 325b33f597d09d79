#pragma once
// How refined global hypotheses are ranked against their best distinct rival.

#include <cmath>
#include <limits>

#include "drl/core/pose.hpp"

namespace drl {

struct HypothesisRankingConfig {
  /// The best validated hypothesis is accepted only when its score is at least this many
  /// times its best distinct rival's. On Jarvis full scans the truth beats every rival by
  /// >= 1.29; with the scan cut to a 120-degree sector, wrong poses won by 1.16 - 1.17 (the
  /// truth second), which 1.2 turns into "ambiguous" instead of a wrong accepted pose.
  double min_ratio_over_rival = 1.2;
  /// Refined poses closer than both are one hypothesis: several search hypotheses on the
  /// same peak converge to the same pose.
  double same_translation = 0.1;  // m
  double same_rotation = radians(3.0);
  /// Only validated hypotheses count as rivals (less conservative; off by default).
  bool rivals_must_validate = false;
};

}  // namespace drl
