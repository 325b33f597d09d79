// Localizer::runGlobal, the global stage of the pipeline (paper section 2.3): hypotheses from
// the GlobalEstimator, each refined and validated from its own starting pose, then ranked
// against its best distinct rival (drl/global/hypothesis_ranking.hpp). Included by
// drl/pipeline/localizer.hpp after the class (an .inl, not a header: it is a part of that
// file, kept apart so that each file holds one step of the pipeline).

namespace drl {

template <class P>
template <class Cloud>
bool Localizer<P>::runGlobal(const Cloud& input, UpdateReport& report) {
  if constexpr (kHasGlobal) {
    if (global_stale_) {
      if constexpr (requires { global.prepare(map_); }) global.prepare(map_);
      global_stale_ = false;
    }
    const auto t0 = Clock::now();
    // A stage that searches around the last accepted pose (re-acquisition after a tracking
    // loss) is given it; a truly global one ignores it.
    const std::vector<PoseHypothesis> hypotheses = estimateHypotheses(global, map_, source_, pose_);
    report.timings.global += seconds(t0, Clock::now());
    // Every hypothesis is refined and validated against its own starting pose, then ranked
    // against its best distinct rival (drl/global/hypothesis_ranking.hpp).
    auto refine = [&](const std::vector<Vec>& points) {
      return [&, pts = &points](const Pose3& start) {
        const auto a = Clock::now();
        RegistrationResult r;
        if (kHasRecovery && config.global_refinement == Stage::Recovery) {
          if constexpr (kHasRecovery) r = recovery.align(map_, *pts, start);
        } else {
          r = tracking.align(map_, *pts, start);
        }
        report.timings.registration += seconds(a, Clock::now());
        return r;
      };
    };
    auto validate = [&](const std::vector<Vec>& points) {
      return [&, pts = &points](const RegistrationResult& r, const Pose3& start) {
        const auto b = Clock::now();
        const Validation v = validateWith(validator, config.global_validation, r, map_, *pts, start,
                                          std::nullopt, input);
        report.timings.validation += seconds(b, Clock::now());
        ++report.stages_run;
        if constexpr (StageObserver<ObserverType>)
          if (pts == &source_) observer.onStage(Stage::Global, r, v);  // not the mirrored
        return v;
      };
    };
    ranking_ =
        refineAndRankWith(hypotheses, refine(source_), validate(source_), config.global_ranking);
    reportGlobalStage(ranking_, hypotheses.size(), report);
    if constexpr (kMirrorable) {
      // The mirrored scan as a rival (LocalizerConfig::min_ratio_over_mirrored): searched and
      // refined like the scan.
      if (ranking_.accepted && config.min_ratio_over_mirrored > 0.0) {
        const HypothesisRanking mirrored = withMirroredScan([&](const std::vector<Vec>& m) {
          const auto t1 = Clock::now();
          const std::vector<PoseHypothesis> found = estimateHypotheses(global, map_, m, pose_);
          report.timings.global += seconds(t1, Clock::now());
          return refineAndRankWith(found, refine(m), validate(m), config.global_ranking);
        });
        const double rival = mirrored.hypotheses.empty() ? 0.0 : mirrored.hypotheses.front().score;
        GlobalReport& g = report.global;
        g.best_over_mirrored =
            rival > 0.0 ? ranking_.hypotheses[*ranking_.best].score / rival : INFINITY;
        if (!(g.best_over_mirrored >= config.min_ratio_over_mirrored)) {
          ranking_.accepted = false;
          ranking_.ambiguous = g.ambiguous = g.mirrored_rival = true;
          report.validation.reasons |= kRejectMirroredScan;
        }
      }
    }
    for (RefinedHypothesis& h : ranking_.hypotheses) {  // kept for users: map frame
      h.initial = toMap(h.initial);
      h.registration.pose = toMap(h.registration.pose);
    }
    return ranking_.accepted;
  } else {
    (void)input;
    (void)report;
    return false;
  }
}

}  // namespace drl
