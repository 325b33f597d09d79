#pragma once
// Parameters of the de-skewing scan assembler (drl/sensors/scan_assembler.hpp).

#include <limits>
#include <string>

namespace drl {

struct ScanAssemblyConfig {
  std::string target_frame = "base_footprint";
  std::string fixed_frame = "odom";
  /// User cut-offs (m), applied on top of the scan's own limits.
  float min_range = 0.0f;
  float max_range = std::numeric_limits<float>::infinity();
  /// Cut-offs relative to the scan's limits: beams with r <= range_min + margin or
  /// r >= range_max - margin are dropped (drivers report saturated beams at range_max).
  float range_min_margin = 0.0f;
  float range_max_margin = 0.0f;
  /// Transform each beam with the sensor pose at its own time. Without it every beam uses the
  /// pose at the reference time (what a naive assembler does).
  bool deskew = true;
  /// Spacing (s) of exact transform lookups across a scan; beams between two of them are
  /// interpolated (linear translation, normalised quaternion lerp: at a few milliseconds
  /// apart it differs from slerp by far less than a micrometre). 0 = exact lookup per beam.
  double deskew_knot_interval = 0.005;
  /// Keep the beam intensities in the cloud when the scan has them.
  bool keep_intensities = false;
  /// > 0: each beam that returned nothing (+inf, or r >= range_max - range_max_margin, as
  /// drivers report it) between the scan's first and last return gives the point this far
  /// (m) along it, in the target frame (append's `no_return_ends`): the occupancy updater
  /// clears free space along it (map_update.no_return_range). NaN beams are errors, not
  /// "nothing there", and give nothing.
  float no_return_range = 0.0f;
};

}  // namespace drl
