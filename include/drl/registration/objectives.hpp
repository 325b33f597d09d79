#pragma once
// Objective tags selecting the residual of an ICP policy at compile time.
//  - PointToPoint: |R p + t - q| (Besl & McKay 1992), closed-form alignment per iteration;
//  - PointToLine:  n_q . (R p + t - q) in 2D (Censi's PL-ICP, 2008);
//  - PointToPlane: n_q . (R p + t - q) in 3D (Chen & Medioni 1992).

namespace drl {

struct PointToPoint {};
struct PointToLine {};
struct PointToPlane {};

}  // namespace drl
