#pragma once
// Objective tags selecting the residual of an ICP policy at compile time.
//  - PointToPoint: |R p + t - q| (Besl & McKay 1992), closed-form alignment per iteration;
//  - PointToLine:  n_q . (R p + t - q) in 2D (Censi's PL-ICP, 2008);
//  - PointToPlane: n_q . (R p + t - q) in 3D (Chen & Medioni 1992).
// PointToPoint and PointToLine are still defined in icp_2d.hpp; they are only declared here so
// 3D code can name them without pulling in the planar headers. Tags are never instantiated, so
// the declaration suffices. Once icp_2d.hpp includes this header, their definitions move here.

namespace drl {

struct PointToPoint;
struct PointToLine;
struct PointToPlane {};

}  // namespace drl
