#pragma once
// The global stage's part of the update report, from the ranking of its refined hypotheses
// (paper section 2.3 and drl/global/hypothesis_ranking.hpp).

#include <algorithm>
#include <cstdint>

#include "drl/global/hypothesis_ranking.hpp"
#include "drl/pipeline/update_report.hpp"

namespace drl {

/// Fills report.global, report.stage and the reported registration / validation: the best
/// validated hypothesis even when it is not accepted (ambiguous), so a user sees what was
/// found; the status says whether it was accepted.
inline void reportGlobalStage(const HypothesisRanking& ranking, std::size_t searched,
                              UpdateReport& report) {
  GlobalReport& g = report.global;
  g.ran = true;
  g.searched = static_cast<std::uint32_t>(searched);
  g.distinct = static_cast<std::uint32_t>(ranking.hypotheses.size());
  g.validated = static_cast<std::uint32_t>(
      std::count_if(ranking.hypotheses.begin(), ranking.hypotheses.end(),
                    [](const RefinedHypothesis& h) { return h.validation.accepted; }));
  g.ambiguous = ranking.ambiguous;
  g.best_over_rival = ranking.best_over_rival;
  g.reported = static_cast<std::uint32_t>(
      std::min<std::size_t>(ranking.hypotheses.size(), GlobalReport::kMaxHypotheses));
  for (std::uint32_t k = 0; k < g.reported; ++k) {
    const RefinedHypothesis& h = ranking.hypotheses[k];
    g.hypotheses[k] = {h.registration.pose, h.search_score, h.score, h.over_rival,
                       h.validation.accepted};
  }
  report.stage = Stage::Global;
  if (ranking.best) {
    report.registration = ranking.hypotheses[*ranking.best].registration;
    report.validation = ranking.hypotheses[*ranking.best].validation;
  } else if (!ranking.hypotheses.empty()) {
    report.registration = ranking.hypotheses.front().registration;
    report.validation = ranking.hypotheses.front().validation;
  }
}

}  // namespace drl
