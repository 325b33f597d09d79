#pragma once
// The stages of one update (paper section 2.5): tracking, recovery, global estimation.

#include <cstdint>

namespace drl {

enum class Stage : std::uint8_t { None, Tracking, Recovery, Global };

inline const char* toString(Stage s) {
  switch (s) {
    case Stage::None:
      return "none";
    case Stage::Tracking:
      return "tracking";
    case Stage::Recovery:
      return "recovery";
    case Stage::Global:
      return "global";
  }
  return "unknown";
}

}  // namespace drl
