#pragma once
// Placeholders for the optional pipeline slots; `if constexpr` removes them entirely, so a
// pipeline without recovery, global estimation or map updates pays nothing for them.

#include <type_traits>

namespace drl {

/// An empty stage (no recovery / no global estimation).
struct NoStage {};

/// No map update.
struct NoMapUpdate {};

/// Observer hooks; the default does nothing and compiles to nothing.
struct NoObserver {
  template <class Report>
  void onUpdate(const Report&) {}
};

template <class T>
inline constexpr bool is_no_stage_v = std::is_same_v<T, NoStage>;

}  // namespace drl
