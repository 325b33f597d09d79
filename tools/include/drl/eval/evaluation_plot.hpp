#pragma once
// The evaluation figure (paths in the xy plane over the occupancy grid, errors over time) is
// drawn by scripts/plot_evaluation.py with matplotlib. This header writes what the script
// reads into a scratch folder (per-estimate errors, the paths, the grid as an 8-bit grey PNG)
// and runs it with a python3 that can import matplotlib.

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>
#include <system_error>
#include <vector>

#include "drl/core/error.hpp"
#include "drl/core/occupancy_grid.hpp"
#include "drl/core/pose.hpp"
#include "drl/eval/png_writer.hpp"
#include "drl/eval/trajectory_evaluation.hpp"

extern char** environ;

namespace drl::eval {

struct PlotOptions {
  std::string script;                  ///< path of scripts/plot_evaluation.py
  std::string title;                   ///< default: the script's (the CSV's name)
  const OccupancyGrid* map = nullptr;  ///< drawn under the paths when set
  int width = 1200;                    ///< pixels
};

namespace detail {

/// Runs argv[0] (searched in PATH) with `args`; its exit code, or -1 when it could not be
/// started or did not exit normally. `quiet` sends its output to /dev/null.
inline int runProgram(const std::vector<std::string>& args, bool quiet) {
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  if (quiet) {
    posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  }
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) return -1;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return -1;
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

/// A scratch folder, removed with everything in it when this goes out of scope.
class ScratchFolder {
 public:
  ScratchFolder() {
    static std::atomic<unsigned> counter{0};
    std::error_code ec;
    path_ = std::filesystem::temp_directory_path(ec) /
            ("drl_plot." + std::to_string(static_cast<long>(::getpid())) + "." +
             std::to_string(counter++));
    if (ec || !std::filesystem::create_directory(path_, ec) || ec) {
      throw Error("plot: cannot create a scratch folder '" + path_.string() + "'");
    }
  }
  ScratchFolder(const ScratchFolder&) = delete;
  ScratchFolder& operator=(const ScratchFolder&) = delete;
  ~ScratchFolder() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  std::string file(const char* name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

inline void writeXyCsv(const std::string& path, const Trajectory& trajectory) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw Error("cannot write CSV file '" + path + "'");
  std::fprintf(f, "t,x,y\n");
  for (const auto& p : trajectory) {
    std::fprintf(f, "%.9f,%.9f,%.9f\n", p.stamp, p.pose.translation().x(),
                 p.pose.translation().y());
  }
  if (std::fclose(f) != 0) throw Error("error writing CSV file '" + path + "'");
}

inline std::string number(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

}  // namespace detail

/// Per-estimate errors as CSV: t,trans_err_m,rot_err_deg,est_x,est_y,est_yaw_rad,gt_x,gt_y,
/// gt_yaw_rad (drl_evaluate --errors-csv, and what the plot script reads).
inline void writeErrorsCsv(const std::string& path, const EvaluationResult& r) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw Error("cannot write CSV file '" + path + "'");
  std::fprintf(f, "t,trans_err_m,rot_err_deg,est_x,est_y,est_yaw_rad,gt_x,gt_y,gt_yaw_rad\n");
  for (const auto& e : r.errors) {
    std::fprintf(f, "%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f\n", e.stamp, e.translation,
                 degrees(e.rotation), e.estimate.translation().x(), e.estimate.translation().y(),
                 yawOf(e.estimate), e.ground_truth.translation().x(),
                 e.ground_truth.translation().y(), yawOf(e.ground_truth));
  }
  if (std::fclose(f) != 0) throw Error("error writing CSV file '" + path + "'");
}

/// The occupancy grid as an 8-bit grey PNG, top row first: the cell value 0 .. 100, 255 for
/// unknown.
inline void writeOccupancyCodesPng(const std::string& path, const OccupancyGrid& g) {
  std::vector<std::uint8_t> codes(static_cast<std::size_t>(g.width) *
                                  static_cast<std::size_t>(g.height));
  std::size_t k = 0;
  for (int j = g.height - 1; j >= 0; --j) {
    for (int i = 0; i < g.width; ++i) {
      const std::int8_t v = g.at(i, j);
      codes[k++] = v < 0 ? 255 : static_cast<std::uint8_t>(std::min<int>(v, 100));
    }
  }
  writePng(path, g.width, g.height, codes, PngFormat::Gray);
}

/// A python3 that can import matplotlib and numpy: $DRL_PYTHON when set (and only it), else
/// python3 from PATH, else /usr/bin/python3. Throws drl::Error saying what to install.
inline std::string findPlotPython() {
  std::vector<std::string> candidates;
  if (const char* env = std::getenv("DRL_PYTHON"); env != nullptr && *env != '\0') {
    candidates = {env};
  } else {
    candidates = {"python3", "/usr/bin/python3"};
  }
  std::string tried;
  for (const std::string& py : candidates) {
    if (detail::runProgram({py, "-c", "import matplotlib, numpy"}, true) == 0) return py;
    tried += (tried.empty() ? "" : ", ") + py;
  }
  throw Error("--plot needs python3 with matplotlib and numpy, and none of " + tried +
              " can import them (Debian: apt-get install python3-matplotlib python3-numpy; "
              "or set DRL_PYTHON to a python3 that has them)");
}

/// Draws the figure into `path` (PNG). gt_in_frame is the ground truth as compared (see
/// groundTruthInEstimateFrame). Throws drl::Error when python3/matplotlib is missing, the
/// script is not found or fails (its message is on stderr), or `path` cannot be written.
inline void writeEvaluationPlot(const std::string& path, const EvaluationResult& result,
                                const Trajectory& estimate, const Trajectory& gt_in_frame,
                                const PlotOptions& options) {
  if (estimate.empty()) throw Error("plot: the estimated trajectory is empty");
  std::error_code ec;
  if (!std::filesystem::is_regular_file(options.script, ec)) {
    throw Error("plot: the plot script '" + options.script + "' does not exist");
  }
  const std::string python = findPlotPython();
  const detail::ScratchFolder scratch;
  std::vector<std::string> args = {python,           options.script,
                                   "--errors",       scratch.file("errors.csv"),
                                   "--estimate",     scratch.file("estimate.csv"),
                                   "--ground-truth", scratch.file("ground_truth.csv"),
                                   "--width",        std::to_string(options.width)};
  writeErrorsCsv(args[3], result);
  detail::writeXyCsv(args[5], estimate);
  detail::writeXyCsv(args[7], gt_in_frame);
  // "--title=..." and "--" keep a title or a path starting with '-' from reading as an option.
  if (!options.title.empty()) args.push_back("--title=" + options.title);
  if (options.map != nullptr) {
    const OccupancyGrid& g = *options.map;
    writeOccupancyCodesPng(scratch.file("map.png"), g);
    args.insert(args.end(),
                {"--map", scratch.file("map.png"), "--map-resolution", detail::number(g.resolution),
                 "--map-origin", detail::number(g.origin.translation().x()),
                 detail::number(g.origin.translation().y()), detail::number(yawOf(g.origin))});
  }
  args.insert(args.end(), {"--", path});
  const int rc = detail::runProgram(args, false);
  if (rc != 0) {
    throw Error("plot '" + path + "' not written: " + options.script +
                (rc < 0 ? " could not be run" : " exited with code " + std::to_string(rc)));
  }
}

}  // namespace drl::eval
