#pragma once
// Helpers shared by the tests: where the shared datasets are, and skipping when they are not.

#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <string>

namespace drl::test {

/// Path inside ../shared (the datasets), or "" when that folder is absent.
inline std::string sharedPath(const std::string& relative) {
  const std::filesystem::path p = std::filesystem::path(DRL_SHARED_DIR) / relative;
  return std::filesystem::exists(p) ? p.string() : std::string();
}

/// Path inside ../shared, or "" after a WARN that the test is skipped because it is absent.
inline std::string sharedPathOrWarn(const std::string& relative) {
  std::string path = sharedPath(relative);
  if (path.empty()) {
    WARN("SKIPPED: " << relative << " not found under " << DRL_SHARED_DIR
                     << " (the shared datasets are absent)");
  }
  return path;
}

/// `config` with the ICP stages' wall-time limits (max_time) lifted: tests check results, and
/// under the sanitizers on a slow or loaded machine an alignment the clock cuts short would
/// make them depend on the machine's speed (a 6 DoF update takes 30-50 ms there; tracking
/// stops at 50 ms by default).
template <class PipelineConfig>
PipelineConfig withoutWallTimeLimits(PipelineConfig config) {
  config.tracking.icp.max_time = 1e9;
  config.recovery.icp.max_time = 1e9;
  return config;
}

/// Directory of the built tools (set by ctest), falling back to the build tree.
inline std::string toolsDir() {
  const char* env = std::getenv("DRL_TOOLS_DIR");
  return env ? std::string(env) : std::string(DRL_BINARY_DIR) + "/tools";
}

/// A scratch directory for one test case, emptied first. ctest runs every test case as its own
/// process, in parallel, so the directory is keyed by the running test case as well as by
/// `name`: two cases that ask for the same name never empty each other's files.
inline std::filesystem::path scratchDir(const std::string& name) {
  const std::string test_case = Catch::getResultCapture().getCurrentTestName();
  const auto key = std::hash<std::string>{}(test_case);
  const auto dir = std::filesystem::path(DRL_BINARY_DIR) / "test_scratch" / name /
                   std::to_string(key % 1000000007u);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

/// Writes `text` to a file `file` in the (emptied) scratch directory `dir`; returns its path.
inline std::string writeScratchFile(const std::string& dir, const std::string& file,
                                    const std::string& text) {
  const auto path = scratchDir(dir) / file;
  std::ofstream(path) << text;
  return path.string();
}

/// Converts a ROS 1 bag with tools/rosbag_to_dataset into test_scratch/<name>/dataset, once
/// per test process; "" when python3-rosbag is missing or the conversion fails (the caller
/// skips with a message).
inline std::string convertBag(
    const std::string& bag, const std::string& name,
    const std::string& options = "--ground-truth-topic /pose_ground_truth") {
  static std::map<std::string, std::string> converted;
  const std::string key = bag + "|" + name + "|" + options;
  if (auto it = converted.find(key); it != converted.end()) return it->second;
  if (std::system("/usr/bin/python3 -c 'import rosbag' 2>/dev/null") != 0) return "";
  const auto out = scratchDir(name) / "dataset";
  const std::string cmd = "/usr/bin/python3 " DRL_SOURCE_DIR "/tools/rosbag_to_dataset '" + bag +
                          "' '" + out.string() + "' " + options + " > /dev/null";
  if (std::system(cmd.c_str()) != 0) return "";
  return converted[key] = out.string();
}

}  // namespace drl::test

/// Skips the rest of a test (with a message) when a shared dataset file is missing.
#define DRL_REQUIRE_SHARED(var, relative)                          \
  const std::string var = ::drl::test::sharedPathOrWarn(relative); \
  if (var.empty()) return
