#pragma once
// Trajectories in the TUM format: one pose per line, "t x y z qx qy qz qw", '#' comments.

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "drl/core/error.hpp"
#include "drl/core/pose.hpp"

namespace drl {

struct StampedPose {
  double stamp = 0.0;
  Pose3 pose = Pose3::Identity();
};

using Trajectory = std::vector<StampedPose>;

/// Reads a TUM trajectory; throws drl::Error naming the file and line on malformed input.
inline Trajectory readTumTrajectory(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error("cannot open trajectory file '" + path + "'");
  Trajectory out;
  std::string line;
  std::size_t line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream ss(line);
    double v[8];
    for (double& x : v) {
      if (!(ss >> x)) {
        throw Error("trajectory file '" + path + "' line " + std::to_string(line_no) +
                    ": expected 8 numbers 't x y z qx qy qz qw'");
      }
    }
    for (double x : v) {
      if (!std::isfinite(x)) {
        throw Error("trajectory file '" + path + "' line " + std::to_string(line_no) + ": non-finite value");
      }
    }
    const Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
    if (q.norm() < 1e-6) {
      throw Error("trajectory file '" + path + "' line " + std::to_string(line_no) + ": zero quaternion");
    }
    out.push_back({v[0], makePose3(Eigen::Vector3d(v[1], v[2], v[3]), q)});
  }
  return out;
}

inline void writeTumLine(std::FILE* f, const StampedPose& p) {
  const Eigen::Quaterniond q(p.pose.linear());
  const Eigen::Vector3d& t = p.pose.translation();
  std::fprintf(f, "%.9f %.9f %.9f %.9f %.9f %.9f %.9f %.9f\n", p.stamp, t.x(), t.y(), t.z(), q.x(),
               q.y(), q.z(), q.w());
}

inline void writeTumTrajectory(const std::string& path, const Trajectory& trajectory) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw Error("cannot write trajectory file '" + path + "'");
  for (const auto& p : trajectory) writeTumLine(f, p);
  if (std::fclose(f) != 0) throw Error("error writing trajectory file '" + path + "'");
}

}  // namespace drl
