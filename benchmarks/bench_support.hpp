#pragma once
// Shared set-up for the benchmarks: locating ../shared, converting a bag into a dataset
// directory once (cached next to the build), and loading the Jarvis scene (map, dataset,
// transform buffer, navigation scans). Nothing here is timed.
//
// Environment overrides:
//   DRL_BENCH_CACHE        folder for converted datasets (default <build>/bench_cache)
//   DRL_ROSBAG_TO_DATASET  converter (default <source>/tools/rosbag_to_dataset)

#include <benchmark/benchmark.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <optional>
#include <string>
#include <system_error>
#include <vector>

#include "drl/adapters/yaml_occupancy_grid.hpp"
#include "drl/core/laser_scan.hpp"
#include "drl/core/pose.hpp"
#include "drl/core/transform_buffer.hpp"
#include "drl/replay/dataset.hpp"

namespace drl::bench {

namespace fs = std::filesystem;

/// The shared data folder (DRL_SHARED_DIR), or nullopt when it is not there.
inline std::optional<fs::path> sharedDir() {
  std::error_code ec;
  const fs::path dir(DRL_SHARED_DIR);
  if (!fs::is_directory(dir / "datasets", ec)) return std::nullopt;
  return dir;
}

/// <build>/bench_cache, <build> being the parent of the executable's folder
/// (<build>/benchmarks/bench_x), unless DRL_BENCH_CACHE says otherwise.
inline fs::path cacheDir() {
  if (const char* env = std::getenv("DRL_BENCH_CACHE"); env && *env) return fs::path(env);
  std::error_code ec;
  const fs::path exe = fs::canonical("/proc/self/exe", ec);
  if (ec) return fs::temp_directory_path() / "drl_bench_cache";
  return exe.parent_path().parent_path() / "bench_cache";
}

/// The bag converter of this source tree (this header lives in <source>/benchmarks).
inline fs::path converterPath() {
  if (const char* env = std::getenv("DRL_ROSBAG_TO_DATASET"); env && *env) return fs::path(env);
  return fs::path(__FILE__).parent_path().parent_path() / "tools" / "rosbag_to_dataset";
}

/// Returns `cache/name`, converting `bag` into it first when it holds no dataset yet. The
/// conversion writes to a temporary folder that is renamed at the end, so an interrupted run
/// never leaves a half-written cache behind. Throws drl::Error when the conversion fails.
inline fs::path ensureDataset(const fs::path& bag, const std::string& name,
                              const std::string& extra_args) {
  const fs::path cache = cacheDir();
  const fs::path out = cache / name;
  std::error_code ec;
  if (fs::exists(out / "dataset.txt", ec)) return out;
  fs::create_directories(cache, ec);
  const fs::path tmp = cache / (name + ".tmp." + std::to_string(::getpid()));
  const fs::path log = cache / (name + ".convert.log");
  fs::remove_all(tmp, ec);
  const std::string cmd = "'" + converterPath().string() + "' '" + bag.string() + "' '" +
                          tmp.string() + "' " + extra_args + " > '" + log.string() + "' 2>&1";
  std::printf("converting %s -> %s (once; cached)\n", bag.c_str(), out.c_str());
  std::fflush(stdout);
  const int status = std::system(cmd.c_str());
  if (status == -1 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    fs::remove_all(tmp, ec);
    throw Error("dataset conversion failed (see " + log.string() + "): " + cmd);
  }
  fs::rename(tmp, out, ec);
  if (ec && !fs::exists(out / "dataset.txt"))
    throw Error("cannot move " + tmp.string() + " to " + out.string());
  fs::remove_all(tmp, ec);  // another process won the race
  return out;
}

/// The Jarvis recording (ISEP's Jarvis robot, circular path) and its 10 mm map.
struct JarvisScene {
  static constexpr const char* kNavTopic = "/driver_laser_navigation/laser_scan";
  static constexpr const char* kBaseFrame = "base_footprint";
  static constexpr const char* kOdomFrame = "odom";

  OccupancyGrid grid;
  Dataset data;
  TransformBuffer tf;
  Pose3 initial_pose = toPose3(makePose2(14.937, 6.079, 3.110));  // base_footprint in map

  const std::vector<LaserScan>& navScans() const { return data.scans.at(kNavTopic); }
};

/// Loads the scene; nullopt (with a message on stdout) when the shared data is absent.
inline std::optional<JarvisScene> loadJarvis() {
  const auto shared = sharedDir();
  if (!shared) {
    std::printf("shared data folder '%s' not found: nothing to benchmark\n", DRL_SHARED_DIR);
    return std::nullopt;
  }
  const fs::path jarvis = *shared / "datasets" / "jarvis";
  const fs::path bag = jarvis / "jarvis_circular_path_fast.bag";
  const fs::path map = jarvis / "i-108_10mm.yaml";
  if (!fs::exists(bag) || !fs::exists(map)) {
    std::printf("Jarvis bag or map missing under '%s': nothing to benchmark\n", jarvis.c_str());
    return std::nullopt;
  }
  JarvisScene s;
  s.grid = loadOccupancyGrid(map.string());
  s.data =
      readDataset(ensureDataset(bag, "jarvis", "--ground-truth-topic /pose_ground_truth").string());
  if (!s.data.scans.count(JarvisScene::kNavTopic)) {
    throw Error(std::string("Jarvis dataset has no topic ") + JarvisScene::kNavTopic);
  }
  s.data.fillTransformBuffer(s.tf);
  return s;
}

/// Every benchmark's main: Google Benchmark's flags, then `body`, which prepares its data,
/// registers the benchmarks and calls runRegistered() while that data is alive (it may return
/// early when there is nothing to run). An exception is a message on stderr and exit code 1.
template <class Body>
int benchmarkMain(const char* name, int argc, char** argv, Body body) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  try {
    body();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", name, e.what());
    return 1;
  }
  return 0;
}

/// Runs the registered benchmarks (from benchmarkMain's body).
inline void runRegistered() {
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
}

}  // namespace drl::bench
