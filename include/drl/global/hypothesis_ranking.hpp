#pragma once
// Final decision of a global localization: which refined hypothesis, if any, to accept.
//
// A fixed acceptance threshold is not enough. In a long room the wrong poses that come close
// are slides along the long axis with the heading right (the side walls still match), and
// the 180-degree turn of a nearly symmetric room also matches most of the scan: on the Jarvis
// recording such rivals reach inlier ratios of 0.5 - 0.6 after refinement, so a wrong pose can
// pass a validator set to 0.6 whenever the true pose is not in the list. What tells the truth
// from them is the margin: the true pose explains clearly more of the scan than its best
// DISTINCT rival. So every refined hypothesis is compared with the best other hypothesis that
// did not converge to the same pose, and the best validated one is accepted only when it beats
// that rival by min_ratio_over_rival; otherwise the result is flagged ambiguous and no pose is
// accepted (a symmetric room gives two or more equally good poses, and guessing among them
// would be a wrong pose half of the time).
//
// Rivals are counted whether they passed validation or not: a rival that fails the inlier
// threshold by a hair is as much a reason for doubt as one that passes it.

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <utility>
#include <vector>

#include "drl/core/pose.hpp"
#include "drl/core/pose_hypothesis.hpp"
#include "drl/global/hypothesis_ranking_config.hpp"
#include "drl/registration/registration_result.hpp"
#include "drl/validation/euclidean_validator.hpp"
#include "drl/validation/validation.hpp"

namespace drl {

/// One search hypothesis after refinement (registration) and validation.
struct RefinedHypothesis {
  Pose3 initial = Pose3::Identity();  // the global search's pose
  double search_score = 0.0;          // the global search's score
  RegistrationResult registration;    // registration.pose is the refined pose
  Validation validation;
  /// Ranking score (inlier ratio of the refined pose), and the best other distinct
  /// hypothesis' score divided into it (filled by rankHypotheses; +inf without rivals).
  double score = 0.0;
  double over_rival = std::numeric_limits<double>::infinity();

  const Pose3& pose() const { return registration.pose; }
};

struct HypothesisRanking {
  /// Distinct refined hypotheses, best score first (merged duplicates removed).
  std::vector<RefinedHypothesis> hypotheses;
  /// Index of the best validated hypothesis, and of its best distinct rival.
  std::optional<std::size_t> best;
  std::optional<std::size_t> rival;
  /// best score / rival score (+inf without a rival).
  double best_over_rival = std::numeric_limits<double>::infinity();
  bool ambiguous = false;  // a validated best exists but a distinct rival scores alike
  bool accepted = false;   // a validated, unambiguous best exists

  /// The accepted hypothesis, or nullptr.
  const RefinedHypothesis* acceptedHypothesis() const {
    return accepted ? &hypotheses[*best] : nullptr;
  }
};

/// Ranks refined + validated hypotheses (see the file comment).
inline HypothesisRanking rankHypotheses(std::vector<RefinedHypothesis> refined,
                                        const HypothesisRankingConfig& c = {}) {
  HypothesisRanking out;
  std::erase_if(refined, [](const RefinedHypothesis& h) { return !isFinite(h.registration.pose); });
  for (RefinedHypothesis& h : refined) h.score = h.validation.inlier_ratio;
  // Best first; among equal inlier ratios the tighter fit.
  std::stable_sort(refined.begin(), refined.end(),
                   [](const RefinedHypothesis& a, const RefinedHypothesis& b) {
                     if (a.score != b.score) return a.score > b.score;
                     return a.validation.inlier_rmse < b.validation.inlier_rmse;
                   });
  auto same = [&](const RefinedHypothesis& a, const RefinedHypothesis& b) {
    const Pose3 d = a.registration.pose.inverse(Eigen::Isometry) * b.registration.pose;
    // Full 3D distance and rotation angle: for planar poses these are the (x, y) distance and
    // the yaw difference, and the same rule then serves the 6 DoF global stages.
    return d.translation().norm() <= c.same_translation &&
           rotationAngle(d.linear()) <= c.same_rotation;
  };
  for (RefinedHypothesis& h : refined) {
    // A duplicate keeps the better (earlier) copy, but a validated duplicate of a rejected
    // copy must not be lost: then the validated one replaces it.
    auto it = std::find_if(out.hypotheses.begin(), out.hypotheses.end(),
                           [&](const RefinedHypothesis& k) { return same(k, h); });
    if (it == out.hypotheses.end()) {
      out.hypotheses.push_back(std::move(h));
    } else if (!it->validation.accepted && h.validation.accepted) {
      *it = std::move(h);
    }
  }
  std::stable_sort(
      out.hypotheses.begin(), out.hypotheses.end(),
      [](const RefinedHypothesis& a, const RefinedHypothesis& b) { return a.score > b.score; });

  // Every hypothesis against its best distinct rival.
  const std::size_t n = out.hypotheses.size();
  for (std::size_t i = 0; i < n; ++i) {
    double rival = -1.0;
    for (std::size_t j = 0; j < n; ++j) {
      if (j == i || (c.rivals_must_validate && !out.hypotheses[j].validation.accepted)) continue;
      rival = std::max(rival, out.hypotheses[j].score);
    }
    RefinedHypothesis& h = out.hypotheses[i];
    h.over_rival = rival < 0.0   ? std::numeric_limits<double>::infinity()
                   : rival > 0.0 ? h.score / rival
                                 : std::numeric_limits<double>::infinity();
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (out.hypotheses[i].validation.accepted) {
      out.best = i;
      break;
    }
  }
  if (!out.best) return out;
  double rival_score = -1.0;
  for (std::size_t j = 0; j < n; ++j) {
    if (j == *out.best || (c.rivals_must_validate && !out.hypotheses[j].validation.accepted))
      continue;
    if (out.hypotheses[j].score > rival_score) {
      rival_score = out.hypotheses[j].score;
      out.rival = j;
    }
  }
  out.best_over_rival = out.hypotheses[*out.best].over_rival;
  out.ambiguous = out.rival.has_value() && !(out.best_over_rival >= c.min_ratio_over_rival);
  out.accepted = !out.ambiguous;
  return out;
}

/// Refines every hypothesis with `refine(start pose) -> RegistrationResult`, validates it
/// against its own starting pose with `validate(result, start pose) -> Validation` (a global
/// result has no prior to stay close to) and ranks the results. The one refinement loop of the
/// global stage: the Localizer passes callables that also time and observe each step.
template <class Refine, class Validate>
HypothesisRanking refineAndRankWith(const std::vector<PoseHypothesis>& hypotheses, Refine&& refine,
                                    Validate&& validate,
                                    const HypothesisRankingConfig& ranking = {}) {
  std::vector<RefinedHypothesis> refined;
  refined.reserve(hypotheses.size());
  for (const PoseHypothesis& h : hypotheses) {
    RefinedHypothesis r;
    r.initial = h.pose;
    r.search_score = h.score;
    r.registration = refine(h.pose);
    r.validation = validate(r.registration, h.pose);
    refined.push_back(std::move(r));
  }
  return rankHypotheses(std::move(refined), ranking);
}

/// refineAndRankWith for a registration policy (align(map, source, guess); taken by
/// forwarding reference, so stateful ones work too) and a validator policy.
template <class Registration, class Map, class Validator = EuclideanValidator>
HypothesisRanking refineAndRank(const std::vector<PoseHypothesis>& hypotheses,
                                Registration&& registration, const Map& map,
                                const std::vector<typename Map::Vec>& source,
                                const ValidationConfig& validation,
                                const HypothesisRankingConfig& ranking = {},
                                const Validator& validator = {}) {
  return refineAndRankWith(
      hypotheses, [&](const Pose3& guess) { return registration.align(map, source, guess); },
      [&](const RegistrationResult& result, const Pose3& start) {
        return validator.validate(validation, result, map, source, start, std::nullopt);
      },
      ranking);
}

}  // namespace drl
