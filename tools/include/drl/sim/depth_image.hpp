#pragma once
// Depth images as PNG, to look at what the depth simulator renders: depth mapped through a
// perceptually ordered colour ramp (near = dark blue, far = yellow), invalid pixels black.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "drl/core/error.hpp"
#include "drl/eval/png_writer.hpp"

namespace drl::sim {

/// RGB bytes of a depth image (row-major, `depth` 0 or non-finite = invalid).
inline std::vector<std::uint8_t> colorizeDepth(const std::vector<float>& depth, float min_depth,
                                               float max_depth) {
  // Viridis sampled at 5 stops, interpolated linearly: monotonic in lightness, so nearer is
  // always darker whatever the display.
  static constexpr std::array<std::array<float, 3>, 5> stops = {
      {{68, 1, 84}, {59, 82, 139}, {33, 145, 140}, {94, 201, 98}, {253, 231, 37}}};
  std::vector<std::uint8_t> rgb(depth.size() * 3, 0);
  const float span = std::max(max_depth - min_depth, 1e-6f);
  for (std::size_t i = 0; i < depth.size(); ++i) {
    const float z = depth[i];
    if (!(z > 0.0f) || !std::isfinite(z)) continue;
    const float a = std::clamp((z - min_depth) / span, 0.0f, 1.0f) * 4.0f;
    const auto k = std::min(3, static_cast<int>(a));
    const float f = a - static_cast<float>(k);
    for (int c = 0; c < 3; ++c) {
      const float v = stops[k][c] * (1.0f - f) + stops[k + 1][c] * f;
      rgb[3 * i + c] = static_cast<std::uint8_t>(std::lround(v));
    }
  }
  return rgb;
}

inline void writeDepthPng(const std::string& path, int width, int height,
                          const std::vector<float>& depth, float min_depth, float max_depth) {
  if (depth.size() != static_cast<std::size_t>(width) * static_cast<std::size_t>(height)) {
    throw Error("depth PNG: image size does not match the depth buffer");
  }
  eval::writePng(path, width, height, colorizeDepth(depth, min_depth, max_depth));
}

}  // namespace drl::sim
