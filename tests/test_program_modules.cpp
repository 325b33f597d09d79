// drl_localize keeps PCL out of a 3 DoF run: its parts that need PCL (the 6 DoF program, the
// feature-based global stage) are the module drl_localize_pcl.so, loaded only when a run needs
// them (examples/pcl_parts.hpp). The dynamic loader's own trace (LD_DEBUG=files) says which
// libraries a run mapped.
#include <sys/wait.h>

#include <catch2/catch.hpp>
#include <cstdlib>
#include <drl/io/map_server_writer.hpp>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "circling_room_program.hpp"

namespace test_program_modules {

namespace {

struct Outcome {
  int exit_code = -1;
  std::string output;  // stdout and stderr, the loader's trace among them
};

/// Runs `command` with the dynamic loader tracing the files it maps, output captured.
Outcome runTraced(const std::filesystem::path& dir, const std::string& command) {
  const std::filesystem::path out = dir / "traced.txt";
  const std::string traced = "LD_DEBUG=files " + command + " > '" + out.string() + "' 2>&1";
  const int status = std::system(traced.c_str());
  std::ifstream in(out);
  std::stringstream text;
  text << in.rdbuf();
  UNSCOPED_INFO(traced << "\n" << text.str().substr(0, 4000));
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, text.str()};
}

bool mapsPcl(const std::string& trace) {
  return trace.find("libpcl_") != std::string::npos || trace.find("libvtk") != std::string::npos;
}

const std::filesystem::path kBuiltProgram =
    std::filesystem::path(DRL_BINARY_DIR) / "examples" / "drl_localize";
const std::filesystem::path kBuiltModule =
    std::filesystem::path(DRL_BINARY_DIR) / "examples" / "drl_localize_pcl.so";

}  // namespace

TEST_CASE("drl_localize tracks on a grid map without mapping PCL, even with no module") {
  const drl::test::CirclingRoomRun room = drl::test::circlingRoomRun("program_modules_grid");
  const std::filesystem::path map = room.dir / "map.yaml";
  drl::writeOccupancyGrid(room.world, map.string());
  // A copy of the program alone in a directory: its module is nowhere to be found.
  const std::filesystem::path lonely = room.dir / "bin" / "drl_localize";
  std::filesystem::create_directories(lonely.parent_path());
  std::filesystem::copy_file(kBuiltProgram, lonely,
                             std::filesystem::copy_options::overwrite_existing);
  const std::filesystem::path trajectory = room.dir / "est.tum";
  const Outcome run = runTraced(
      room.dir, "'" + lonely.string() + "' --dataset '" + (room.dir / "dataset").string() +
                    "' --map '" + map.string() + "' --initial-pose '" + room.start_pose +
                    "' --quiet --trajectory '" + trajectory.string() + "'");
  REQUIRE(run.exit_code == 0);
  CHECK_FALSE(mapsPcl(run.output));
  CHECK(run.output.find("drl_localize_pcl.so") == std::string::npos);
  // Every scan but the first few tracked: one pose per line.
  std::ifstream in(trajectory);
  std::size_t poses = 0;
  for (std::string line; std::getline(in, line);) poses += !line.empty() && line[0] != '#';
  CHECK(poses + 5 >= room.data.scans.begin()->second.size());
}

TEST_CASE("drl_localize without its module refuses a point-cloud map, naming where it looked") {
  const std::filesystem::path dir = drl::test::scratchDir("program_modules_missing");
  const std::filesystem::path lonely = dir / "drl_localize";
  std::filesystem::copy_file(kBuiltProgram, lonely,
                             std::filesystem::copy_options::overwrite_existing);
  const Outcome run = runTraced(dir, "'" + lonely.string() + "' --dataset '" + dir.string() +
                                         "' --map '" + (dir / "map.ply").string() + "'");
  CHECK(run.exit_code == 2);
  CHECK(run.output.find("drl_localize_pcl.so, not usable here") != std::string::npos);
  CHECK(run.output.find((dir / "drl_localize_pcl.so").string() + ": not there") !=
        std::string::npos);
}

TEST_CASE("drl_localize loads its module for a point-cloud map") {
  if (!std::filesystem::exists(kBuiltModule)) {
    WARN("skipped: drl was built without PCL, so there is no " << kBuiltModule);
    return;
  }
  const std::filesystem::path dir = drl::test::scratchDir("program_modules_cloud");
  // --help with a point-cloud map is the 6 DoF program's help, which lives in the module.
  const Outcome run = runTraced(
      dir, "'" + kBuiltProgram.string() + "' --map '" + (dir / "map.ply").string() + "' --help");
  CHECK(run.exit_code == 0);
  CHECK(run.output.find("drl_localize_pcl.so") != std::string::npos);
  CHECK(mapsPcl(run.output));
  CHECK(run.output.find("6 DoF localization pipeline against a point map") != std::string::npos);
}

}  // namespace test_program_modules
