#pragma once
// Keeps every n-th point (indices 0, n, 2n, ...): the cheapest first reduction of a 200 000
// point depth frame, one pass and no arithmetic on the points. Depth clouds come in pixel
// (row-major) order, so a stride keeps an even spread over the image; pick n coprime with the
// image width (e.g. 7 for 640 columns) to avoid keeping the same columns in every row.

#include <cstddef>
#include <vector>

#include "drl/core/buffer_growth.hpp"
#include "drl/core/error.hpp"

namespace drl {

class StrideSample {
 public:
  explicit StrideSample(std::size_t step = 4, std::size_t offset = 0)
      : step_(step), offset_(offset) {
    if (step == 0) throw Error("stride sample: step must be >= 1");
  }
  std::size_t step() const { return step_; }

  /// out = in[offset], in[offset + step], ... `out` must not alias `in`.
  template <class Vec>
  void filter(const std::vector<Vec>& in, std::vector<Vec>& out) const {
    out.clear();
    if (offset_ >= in.size()) return;
    reserveGrowing(out, (in.size() - offset_ + step_ - 1) / step_);
    for (std::size_t i = offset_; i < in.size(); i += step_) out.push_back(in[i]);
  }

 private:
  std::size_t step_;
  std::size_t offset_;
};

}  // namespace drl
