#pragma once
// floor(x) as an integer, for the voxel keys of the per-point hot loops (6 DoF preprocessing,
// the voxel hash's lookups). Without SSE4.1's roundss, which drl cannot assume (no -march flags
// on anything that links Debian's PCL), std::floor on a float compiles to a dozen instructions
// and a branch per coordinate; truncation and one comparison give the same integer.

#include <cstdint>

namespace drl {

/// floor(x) for -2^31 < x < 2^31 (the caller checks the range; NaN is not allowed). Exact:
/// below 2^24 the truncated value converts back to float exactly, and above it every float is
/// an integer, so the comparison only subtracts one for negative non-integers.
inline std::int32_t floorToInt(float x) {
  const auto truncated = static_cast<std::int32_t>(x);
  return truncated - static_cast<std::int32_t>(x < static_cast<float>(truncated));
}

}  // namespace drl
