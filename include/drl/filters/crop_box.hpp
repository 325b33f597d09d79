#pragma once
// Axis-aligned box crop: keeps the points inside [min, max] (bounds included), or with
// `negative` the points outside it (to cut away, e.g., the operator holding a camera or the
// robot's own body). The box is in the cloud's frame; transform the cloud first for a box in
// another frame. Non-finite points are always dropped.

#include <Eigen/Core>
#include <limits>
#include <vector>

#include "drl/core/error.hpp"

namespace drl {

class CropBox {
 public:
  CropBox()
      : min_(Eigen::Vector3f::Constant(-std::numeric_limits<float>::infinity())),
        max_(Eigen::Vector3f::Constant(std::numeric_limits<float>::infinity())) {}
  CropBox(const Eigen::Vector3f& min, const Eigen::Vector3f& max, bool negative = false)
      : min_(min), max_(max), negative_(negative) {
    if (!(min.array() <= max.array()).all()) {
      throw Error("crop box: every min coordinate must be <= the max coordinate");
    }
  }

  const Eigen::Vector3f& min() const { return min_; }
  const Eigen::Vector3f& max() const { return max_; }
  bool negative() const { return negative_; }

  bool inside(const Eigen::Vector3f& p) const {
    return (p.array() >= min_.array()).all() && (p.array() <= max_.array()).all();
  }
  /// Whether filter() keeps p.
  bool keeps(const Eigen::Vector3f& p) const { return p.allFinite() && inside(p) != negative_; }

  /// `out` must not alias `in`.
  void filter(const std::vector<Eigen::Vector3f>& in, std::vector<Eigen::Vector3f>& out) const {
    out.clear();
    for (const auto& p : in) {
      if (keeps(p)) out.push_back(p);
    }
  }

 private:
  Eigen::Vector3f min_, max_;
  bool negative_ = false;
};

}  // namespace drl
