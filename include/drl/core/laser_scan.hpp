#pragma once
// A planar laser scan with all the timing fields of sensor_msgs/LaserScan, so beams can be
// de-skewed: beam i was measured at stamp + i * time_increment.

#include <cstddef>
#include <string>
#include <vector>

namespace drl {

struct LaserScan {
  double stamp = 0.0;         // time of the first beam (s)
  double receive_time = 0.0;  // when it was recorded (bag time), informational
  std::string frame_id;
  float angle_min = 0.0f;
  float angle_max = 0.0f;
  float angle_increment = 0.0f;
  float time_increment = 0.0f;  // s between beams; 0 when the driver does not report it
  float scan_time = 0.0f;       // s between scans
  float range_min = 0.0f;
  float range_max = 0.0f;
  std::vector<float> ranges;       // may hold NaN / inf for invalid beams
  std::vector<float> intensities;  // empty or one per beam

  double beamTime(std::size_t i) const { return stamp + static_cast<double>(i) * time_increment; }
  double endTime() const { return ranges.empty() ? stamp : beamTime(ranges.size() - 1); }
};

}  // namespace drl
