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
#include <drl/core/pose.hpp>
#include <drl/replay/tracker_trajectory.hpp>
#include <drl/replay/tum_trajectory.hpp>
#include <optional>
#include <string>

#include "program_options.hpp"
#include "program_report.hpp"

namespace {

constexpr const char* kProgram = "drl_traj_to_tum";

struct Options {
  std::string input, output;
  double time_scale = 1e-6;  // microseconds
  double time_origin = 0.0;
  std::optional<double> start_at;
};

void addOptions(CLI::App& app, Options& o) {
  app.add_option("INPUT.traj", o.input, "the tracker's trajectory")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("OUTPUT.tum", o.output, "the TUM trajectory written")->required();
  app.add_option("--time-scale", o.time_scale,
                 "seconds per time unit of the input (default 1e-6: microseconds)")
      ->check(drl::cli::positive());
  app.add_option("--time-origin", o.time_origin, "seconds added to every scaled stamp (default 0)")
      ->check(drl::cli::finite());
  app.add_option_function<double>(
         "--start-at", [&o](double t) { o.start_at = t; },
         "shift the stamps so the first sample is at T seconds (instead of --time-origin; e.g. "
         "the bag's first scan stamp)")
      ->check(drl::cli::finite());
}

}  // namespace

static int run(int argc, char** argv) {
  Options o;
  CLI::App app{"Converts an external tracker's .traj ground truth into a TUM trajectory.",
               kProgram};
  addOptions(app, o);
  app.footer(
      "Exit status: 0 on success, 2 on bad options or an unreadable input, 1 on a write "
      "error.");
  if (const auto code = drl::cli::parse(app, argc, argv)) return *code;
  drl::Trajectory out;
  try {
    out = drl::readTrackerTrajectory(o.input, o.time_scale);
    if (out.empty()) throw drl::cli::BadInput("'" + o.input + "' has no sample");
  } catch (const std::exception& e) {
    return drl::cli::reportBadInput(kProgram, e.what());
  }
  try {
    const double shift = o.start_at ? *o.start_at - out.front().stamp : o.time_origin;
    for (auto& p : out) p.stamp += shift;
    drl::writeTumTrajectory(o.output, out);
    std::printf("%s: %zu samples, %.3f s, stamps %.6f .. %.6f -> %s\n", kProgram, out.size(),
                out.back().stamp - out.front().stamp, out.front().stamp, out.back().stamp,
                o.output.c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", kProgram, e.what());
    return 1;
  }
}

// The summary on standard output is part of the result: a failed write (a full disk, a closed
// pipe) is an error, never exit 0 with the output lost.
int main(int argc, char** argv) {
  return drl::cli::finishStdout("drl_traj_to_tum", run(argc, argv));
}
