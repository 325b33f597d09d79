#pragma once
// Parameters of the orientation-grid re-acquisition stage (drl/global/orientation_search.hpp).

#include <cstdint>

#include "drl/core/error.hpp"
#include "drl/core/pose.hpp"

namespace drl {

struct OrientationSearchConfig {
  double max_yaw = radians(60.0);  // offsets in [-max, max] about the body z axis
  int yaw_steps = 17;
  double max_pitch = radians(30.0);  // about the body y axis
  int pitch_steps = 9;
  std::uint32_t sample_points = 200;  // evenly strided subsample used for scoring
  float score_distance = 0.15f;       // m: a coarse orientation (3.75 deg) is ~20 cm off at 3 m
  double min_score = 0.3;             // fraction of sampled points near the map
  std::uint32_t max_hypotheses = 4;
  double min_separation = radians(10.0);  // distinct hypotheses differ by at least this

  void validate() const {
    if (yaw_steps < 1 || pitch_steps < 1 || sample_points == 0 || max_hypotheses == 0 ||
        !(score_distance > 0.0f) || !(max_yaw >= 0.0) || !(max_pitch >= 0.0)) {
      throw Error("orientation search: steps, points, hypotheses and distances must be positive");
    }
  }
};

}  // namespace drl
