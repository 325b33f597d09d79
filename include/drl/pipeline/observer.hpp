#pragma once
// The Observer policy: optional hooks into the pipeline, for timing recorders, debug dumps or
// metrics. Required: onUpdate(const UpdateReport&) once per update, with the final report.
// Optional (detected at compile time, absent = not called):
//   onStage(Stage, const RegistrationResult&, const Validation&)  after each stage's
//   registration and validation (tracking, recovery, each refined global hypothesis).
// NoObserver does nothing and compiles to nothing.
//
//   struct CountAccepted {
//     int accepted = 0;
//     void onUpdate(const UpdateReport& r) { accepted += r.accepted(); }
//   };

#include "drl/pipeline/stage.hpp"
#include "drl/pipeline/update_report.hpp"
#include "drl/registration/registration_result.hpp"
#include "drl/validation/validation.hpp"

namespace drl {

template <class O>
concept Observer = requires(O& o, const UpdateReport& report) {
  o.onUpdate(report);
};

template <class O>
concept StageObserver = Observer<O> &&
    requires(O& o, Stage s, const RegistrationResult& r, const Validation& v) {
  o.onStage(s, r, v);
};

/// Observer hooks; the default does nothing and compiles to nothing.
struct NoObserver {
  void onUpdate(const UpdateReport&) {}
};

}  // namespace drl
