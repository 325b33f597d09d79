#pragma once
// The stages of one update (paper section 2.5): tracking, recovery, global estimation.

#include <cstdint>

#include "drl/core/enum_names.hpp"

namespace drl {

enum class Stage : std::uint8_t { None, Tracking, Recovery, Global };

inline constexpr EnumName<Stage> kStageNames[] = {{Stage::None, "none"},
                                                  {Stage::Tracking, "tracking"},
                                                  {Stage::Recovery, "recovery"},
                                                  {Stage::Global, "global"}};

inline const char* toString(Stage s) { return enumName(s, kStageNames, "unknown"); }

}  // namespace drl
