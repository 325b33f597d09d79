#pragma once
// An external tracker's ".traj" ground truth (ship_interior_corner's
// climbing_up_and_down_palette_facing_door.traj): one sample per line, comma or space
// separated,
//   time, x, y, z, roll, pitch, yaw
// positions in millimetres, angles in degrees with R = Rz(yaw) Ry(pitch) Rx(roll) (makePose3's
// ZYX convention), in the tracker's own frame.
//
// Time: the datasets README says milliseconds from an unspecified origin, but the samples are
// 40 006 units apart and span 153 998 622 units while the bag lasts 152 s, so the unit is the
// microsecond (25 Hz); the default scale is 1e-6 s per unit. The angle convention is not
// documented either; docs/tilting_laser.md shows how the data pins it down.

#include <cmath>
#include <cstddef>
#include <sstream>
#include <string>

#include "drl/core/error.hpp"
#include "drl/core/pose.hpp"
#include "drl/replay/tum_trajectory.hpp"

namespace drl {

/// Reads a .traj file; stamps are `time * time_scale` seconds. Throws drl::Error naming the
/// file and line on malformed input.
inline Trajectory readTrackerTrajectory(const std::string& path, double time_scale = 1e-6) {
  if (!(time_scale > 0.0) || !std::isfinite(time_scale))
    throw Error("tracker trajectory: time scale must be positive");
  Trajectory out;
  const auto parse = [&](std::size_t line_no, std::istringstream& ss) {
    double v[7];
    for (double& x : v) {
      if (!(ss >> x) || !std::isfinite(x)) {
        throw Error("tracker trajectory '" + path + "' line " + std::to_string(line_no) +
                    ": expected 7 finite numbers 'time, x, y, z, roll, pitch, yaw'");
      }
    }
    out.push_back({v[0] * time_scale, makePose3(v[1] * 1e-3, v[2] * 1e-3, v[3] * 1e-3,
                                                radians(v[4]), radians(v[5]), radians(v[6]))});
  };
  trajectory_detail::forEachDataLine(path, "cannot open tracker trajectory '" + path + "'", true,
                                     parse);
  if (out.empty()) throw Error("tracker trajectory '" + path + "' has no sample");
  return out;
}

}  // namespace drl
