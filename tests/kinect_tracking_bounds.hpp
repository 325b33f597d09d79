#pragma once
// The accuracy 6 DoF tracking of simulated Kinect frames in the ASL arena must reach on a path
// that keeps the map in view (test_spatial_tracking.cpp; test_point_types.cpp holds its other
// point types to the same bounds).

#include <catch2/catch.hpp>
#include <drl/core/pose.hpp>

namespace drl::test {

/// Every frame tracked and none lost, to 5 mm and 0.15 degrees on average. `Run` counts frames,
/// accepted and lost frames and holds the evaluation of the accepted poses (eval).
template <class Run>
void checkTrackedThroughout(const Run& r) {
  CHECK(r.lost == 0);
  CHECK(r.accepted == r.frames);
  CHECK(r.eval.translation.mean <= 0.005);
  CHECK(r.eval.rotation.mean <= radians(0.15));
}

}  // namespace drl::test
