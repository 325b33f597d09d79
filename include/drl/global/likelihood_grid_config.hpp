#pragma once
// Parameters of the likelihood grid that scores global hypotheses (Olson 2009).

namespace drl {

struct LikelihoodGridConfig {
  float resolution = 0.05f;  // m, cell size
  /// Standard deviation of the Gaussian (m); <= 0 uses the resolution: the score must
  /// tolerate the half-cell discretisation of the search lattice without flattening.
  float sigma = 0.0f;
  /// Scores are 0 beyond this many sigmas.
  float truncation_sigmas = 3.0f;
};

}  // namespace drl
