#pragma once
// Robust kernels as iteratively-reweighted least-squares weights w(r) for a residual r.

#include <cmath>

namespace drl {

enum class RobustKernelType { None, Huber, Cauchy, Tukey };

struct RobustKernel {
  RobustKernelType type = RobustKernelType::Huber;
  double scale = 0.05;  // residual (m) where the kernel starts to down-weight

  double weight(double r) const {
    const double a = std::abs(r);
    switch (type) {
      case RobustKernelType::None:
        return 1.0;
      case RobustKernelType::Huber:
        return a <= scale ? 1.0 : scale / a;
      case RobustKernelType::Cauchy:
        return 1.0 / (1.0 + (r / scale) * (r / scale));
      case RobustKernelType::Tukey: {
        if (a >= scale) return 0.0;
        const double u = 1.0 - (r / scale) * (r / scale);
        return u * u;
      }
    }
    return 1.0;
  }
};

}  // namespace drl
