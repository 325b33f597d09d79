#pragma once
// Trajectories in the TUM format: one pose per line, "t x y z qx qy qz qw", '#' comments.

#include <algorithm>
#include <cmath>
#include <cstddef>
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

namespace trajectory_detail {

/// Calls fn(line_no, fields) for every line of a text file that is neither blank nor a '#'
/// comment, `fields` holding the line (commas read as blanks when `commas`). Throws
/// drl::Error(open_error) when the file cannot be opened.
template <typename F>
void forEachDataLine(const std::string& path, const std::string& open_error, bool commas, F&& fn) {
  std::ifstream in(path);
  if (!in) throw Error(open_error);
  std::string line;
  std::size_t line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (commas) std::replace(line.begin(), line.end(), ',', ' ');
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream fields(line);
    fn(line_no, fields);
  }
}

}  // namespace trajectory_detail

/// Reads a TUM trajectory; throws drl::Error naming the file and line on malformed input.
inline Trajectory readTumTrajectory(const std::string& path) {
  Trajectory out;
  const auto parse = [&](std::size_t line_no, std::istringstream& ss) {
    const std::string where = "trajectory file '" + path + "' line " + std::to_string(line_no);
    double v[8];
    for (double& x : v) {
      if (!(ss >> x)) throw Error(where + ": expected 8 numbers 't x y z qx qy qz qw'");
    }
    for (double x : v) {
      if (!std::isfinite(x)) throw Error(where + ": non-finite value");
    }
    const Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
    if (q.norm() < 1e-6) throw Error(where + ": zero quaternion");
    out.push_back({v[0], makePose3(Eigen::Vector3d(v[1], v[2], v[3]), q)});
  };
  trajectory_detail::forEachDataLine(path, "cannot open trajectory file '" + path + "'", false,
                                     parse);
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
