#pragma once
// Placeholders for the optional pipeline slots; `if constexpr` removes them entirely, so a
// pipeline without recovery, global estimation or map updates pays nothing for them.

#include <type_traits>

#include "drl/mapping/map_updater.hpp"
#include "drl/pipeline/observer.hpp"

namespace drl {

/// An empty stage (no recovery / no global estimation).
struct NoStage {};

template <class T>
inline constexpr bool is_no_stage_v = std::is_same_v<T, NoStage>;

}  // namespace drl
