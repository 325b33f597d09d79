#pragma once
// What the programs of examples/ and tools/ write besides their main result, shared so that
// each is written one way: output files opened up front (a bad path is bad input, found
// before minutes of work), the time-per-update table of the summaries, the peak memory, the
// command line recorded in a dataset, and ZYX angles for printing.

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "drl/core/error.hpp"
#include "drl/core/pose.hpp"
#include "drl/eval/statistics.hpp"
#include "program_options.hpp"

namespace drl::cli {

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};
using OutputFile = std::unique_ptr<std::FILE, FileCloser>;

/// `path` opened for writing; an empty path gives no file (the output was not asked for).
/// Throws BadInput when the file cannot be created.
inline OutputFile openOutput(const std::string& path) {
  if (path.empty()) return nullptr;
  OutputFile f(std::fopen(path.c_str(), "w"));
  if (!f) throw BadInput("cannot write '" + path + "'");
  return f;
}

/// Completes an output file opened with openOutput: everything buffered is written and the
/// file closed, and any write that failed on the way (a full disk, a lost mount) is an error
/// naming the file, never a silently shortened output. No file: nothing to do.
inline void closeOutput(OutputFile& f, const std::string& path) {
  if (!f) return;
  const bool failed = std::ferror(f.get()) != 0;
  const bool closed = std::fclose(f.release()) == 0;
  if (failed || !closed)
    throw Error("error writing '" + path + "' (disk full?): output incomplete");
}

/// The exit code of a program whose result went to stdout: `code`, or 1 with a message when
/// writing stdout failed (stdout redirected to a full disk or a closed pipe), so a lost
/// summary is never exit 0.
inline int finishStdout(const std::string& program, int code) {
  if (std::fflush(stdout) == 0 && std::ferror(stdout) == 0) return code;
  std::fprintf(stderr, "%s: error writing standard output: output incomplete\n", program.c_str());
  return code == 0 ? 1 : code;
}

/// A file written only at the end of the run (--save-map): its directory must exist or be
/// creatable and writable now, so a bad path fails before the work, not after it.
inline void requireOutputDirectory(const std::string& path) {
  if (path.empty()) return;
  std::filesystem::path dir = std::filesystem::path(path).parent_path();
  if (dir.empty()) dir = ".";
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir) || access(dir.c_str(), W_OK) != 0)
    throw BadInput("cannot write '" + path + "': its directory cannot be created or written");
}

/// The summaries' table of per-update times (ms): a header, then one row per stage.
inline void printTimeHeader(const char* title = "time per update (ms)") {
  std::printf("  %-26s median   mean    p95\n", title);
}
inline void printTimeRow(const char* name, const std::vector<double>& ms) {
  const eval::ErrorStatistics s = eval::statistics(ms);
  const auto or0 = [](double v) { return std::isfinite(v) ? v : 0.0; };  // no update: 0
  std::printf("    %-22s %7.3f %7.3f %7.3f\n", name, or0(s.median), or0(s.mean), or0(s.p95));
}

/// Peak resident memory of the process so far, MiB.
inline double peakRssMiB() {
  struct rusage ru {};
  getrusage(RUSAGE_SELF, &ru);
  return static_cast<double>(ru.ru_maxrss) / 1024.0;
}

/// The command line as one string (arguments with blanks or quotes quoted), e.g. for the
/// `source` a simulated dataset records.
inline std::string commandLine(const std::string& program, int argc, char** argv) {
  std::string out = program;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    out += " " + (a.find_first_of(" \t;\"'") == std::string::npos ? a : "\"" + a + "\"");
  }
  return out;
}

/// A "key value..." parameter file (a simulated dataset's simulation.txt): a comment line
/// naming `program`, then what `write(stream)` writes, numbers with 10 significant digits.
/// Throws drl::Error when the file cannot be written.
template <class Write>
void writeParameterFile(const std::string& path, const std::string& program, Write write) {
  std::ofstream out(path);
  out.precision(10);
  out << "# " << program << " parameters, one 'key value...' per line\n";
  write(out);
  out.close();
  if (!out) throw Error("error writing " + path);
}

/// (roll, pitch, yaw) of a rotation in makePose3's ZYX convention (R = Rz Ry Rx), pitch in
/// [-pi/2, pi/2]; Eigen's eulerAngles() folds the angles differently.
inline Eigen::Vector3d rollPitchYaw(const Eigen::Matrix3d& r) {
  return {std::atan2(r(2, 1), r(2, 2)), std::asin(std::clamp(-r(2, 0), -1.0, 1.0)),
          std::atan2(r(1, 0), r(0, 0))};
}

}  // namespace drl::cli
