#pragma once
// Random sampling to at most N points (paper section 2.2; the paper's tests use 500, 250 and
// 125 sensor points). Seeded and reproducible: the same seed and inputs give the same output.
// Selection keeps the input order (partial Fisher-Yates over indices, then sorted), so the
// angular order of a scan is preserved.

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <random>
#include <utility>
#include <vector>

namespace drl {

class RandomSample {
 public:
  explicit RandomSample(std::size_t max_points = 500, std::uint64_t seed = 42)
      : max_points_(max_points), rng_(seed) {}

  std::size_t maxPoints() const { return max_points_; }
  /// A new sample size from the next filter() on (the update time budget's knob).
  void setMaxPoints(std::size_t n) { max_points_ = n; }
  void reseed(std::uint64_t seed) { rng_.seed(seed); }

  template <class Vec>
  void filter(const std::vector<Vec>& in, std::vector<Vec>& out) {
    out.clear();
    if (in.size() <= max_points_) {
      out.assign(in.begin(), in.end());
      return;
    }
    indices_.resize(in.size());
    std::iota(indices_.begin(), indices_.end(), 0u);
    for (std::size_t i = 0; i < max_points_; ++i) {
      // Uniform index in [i, n) from the 64-bit engine (std::uniform_int_distribution is not
      // specified identically across standard libraries; this is).
      const std::uint64_t span = in.size() - i;
      const std::size_t j = i + static_cast<std::size_t>(rng_() % span);
      std::swap(indices_[i], indices_[j]);
    }
    std::sort(indices_.begin(), indices_.begin() + static_cast<std::ptrdiff_t>(max_points_));
    out.reserve(max_points_);
    for (std::size_t i = 0; i < max_points_; ++i) out.push_back(in[indices_[i]]);
  }

 private:
  std::size_t max_points_;
  std::mt19937_64 rng_;
  std::vector<std::uint32_t> indices_;
};

}  // namespace drl
