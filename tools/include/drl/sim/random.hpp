#pragma once
// Portable random numbers for the simulator. std::mt19937_64 is fully specified by the
// standard, but std::normal_distribution's algorithm is not (libstdc++ and libc++ differ), so a
// dataset generated with --seed 1 would depend on the standard library. Box-Muller on top of
// the raw engine output keeps the same seed giving the same data everywhere (up to the last
// bit of std::log/std::cos of the platform's libm).

#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>

namespace drl::sim {

/// SplitMix64 finaliser: turns nearby seeds (1, 2, 3...) into unrelated engine seeds.
inline std::uint64_t splitMix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

/// One independent engine per noise source (each laser, the odometry): adding a second laser
/// must not change the noise drawn for the first one.
inline std::mt19937_64 makeRng(std::uint64_t seed, std::uint64_t stream) {
  return std::mt19937_64(splitMix64(splitMix64(seed) ^ splitMix64(stream + 1)));
}

/// Uniform in the open interval (0, 1): never 0, so log() in standardNormal stays finite.
inline double uniformOpen01(std::mt19937_64& rng) {
  return (static_cast<double>(rng() >> 11) + 0.5) * 0x1.0p-53;
}

/// Standard normal sample (Box-Muller; one of the pair is discarded so every call consumes
/// exactly two engine outputs, which keeps streams aligned whatever the caller does).
inline double standardNormal(std::mt19937_64& rng) {
  const double u1 = uniformOpen01(rng);
  const double u2 = uniformOpen01(rng);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

}  // namespace drl::sim
