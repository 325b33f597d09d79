// Converts an external tracker's ".traj" ground truth (ship_interior_corner's
// climbing_up_and_down_palette_facing_door.traj) into a TUM trajectory that drl_evaluate and
// drl/replay/tum_trajectory.hpp read. One sample per line, comma or space separated:
//   time, x, y, z, roll, pitch, yaw
// positions in millimetres, angles in degrees, rotation R = Rz(yaw) Ry(pitch) Rx(roll)
// (makePose3's ZYX convention), all in the tracker's own frame.
//
// (format, units and conventions: drl/replay/tracker_trajectory.hpp).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <drl/core/pose.hpp>
#include <drl/replay/tracker_trajectory.hpp>
#include <drl/replay/tum_trajectory.hpp>
#include <iostream>
#include <string>

namespace {

const char* kUsage = R"(usage: drl_traj_to_tum [options] INPUT.traj OUTPUT.tum
  --time-scale S     seconds per time unit of the input (default 1e-6: microseconds)
  --time-origin T    seconds added to every scaled stamp (default 0)
  --start-at T       shift the stamps so the first sample is at T seconds (instead of
                     --time-origin; e.g. the bag's first scan stamp)
  --help
)";

[[noreturn]] void usage(const std::string& error) {
  std::cerr << "drl_traj_to_tum: " << error << "\n" << kUsage;
  std::exit(2);
}

double number(const std::string& s, const std::string& what) {
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end == s.c_str() || *end != '\0' || !std::isfinite(v))
    usage(what + ": '" + s + "' is not a number");
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  double scale = 1e-6, origin = 0.0, start_at = NAN;
  std::string in_path, out_path;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) usage(arg + " needs a value");
      return argv[++i];
    };
    if (arg == "--help" || arg == "-h") {
      std::cout << kUsage;
      return 0;
    } else if (arg == "--time-scale") {
      scale = number(value(), arg);
      if (!(scale > 0.0)) usage("--time-scale must be positive");
    } else if (arg == "--time-origin") {
      origin = number(value(), arg);
    } else if (arg == "--start-at") {
      start_at = number(value(), arg);
    } else if (arg.rfind("--", 0) == 0) {
      usage("unknown option " + arg);
    } else if (in_path.empty()) {
      in_path = arg;
    } else if (out_path.empty()) {
      out_path = arg;
    } else {
      usage("too many arguments");
    }
  }
  if (out_path.empty()) usage("expected INPUT.traj and OUTPUT.tum");
  try {
    drl::Trajectory out = drl::readTrackerTrajectory(in_path, scale);
    const double shift = std::isfinite(start_at) ? start_at - out.front().stamp : origin;
    for (auto& p : out) p.stamp += shift;
    drl::writeTumTrajectory(out_path, out);
    std::printf("drl_traj_to_tum: %zu samples, %.3f s, stamps %.6f .. %.6f -> %s\n", out.size(),
                out.back().stamp - out.front().stamp, out.front().stamp, out.back().stamp,
                out_path.c_str());
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "drl_traj_to_tum: " << e.what() << "\n";
    return 1;
  }
}
