// Outputs that fail loudly: drl_localize writing its trajectory, its diagnostics or its summary
// to a full disk (Linux's /dev/full: every write fails with ENOSPC) must end with an error
// naming what was lost, never exit 0 with the output silently shortened.
#include <sys/wait.h>

#include <catch2/catch.hpp>
#include <cstdlib>
#include <drl/io/map_server_writer.hpp>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "circling_room_program.hpp"

namespace test_program_outputs {

namespace {

struct Outcome {
  int exit_code = -1;
  std::string stderr_text;
};

/// drl_localize on the circling-room dataset, stdout to `stdout_path`, stderr captured.
Outcome localize(const drl::test::CirclingRoomRun& room, const std::string& extra,
                 const std::string& stdout_path) {
  const std::string exe = std::string(DRL_BINARY_DIR) + "/examples/drl_localize";
  const std::filesystem::path map = room.dir / "map.yaml";
  if (!std::filesystem::exists(map)) drl::writeOccupancyGrid(room.world, map.string());
  const std::filesystem::path err = room.dir / "stderr.txt";
  const std::string command = "'" + exe + "' --dataset '" + (room.dir / "dataset").string() +
                              "' --map '" + map.string() + "' --initial-pose '" + room.start_pose +
                              "' " + extra + " > '" + stdout_path + "' 2> '" + err.string() + "'";
  const int status = std::system(command.c_str());
  std::ifstream in(err);
  std::stringstream text;
  text << in.rdbuf();
  UNSCOPED_INFO(command << "\n" << text.str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, text.str()};
}

}  // namespace

TEST_CASE("drl_localize: a trajectory, diagnostics or summary lost to a full disk is an error") {
  if (!std::filesystem::exists("/dev/full")) {
    WARN("skipped: this system has no /dev/full to fail writes with");
    return;
  }
  const drl::test::CirclingRoomRun room = drl::test::circlingRoomRun("program_outputs");
  const std::string ok_out = (room.dir / "summary.txt").string();

  // The control: the same run into real files succeeds and writes every accepted pose.
  const Outcome ok = localize(room,
                              "--trajectory '" + (room.dir / "est.tum").string() +
                                  "' --diagnostics '" + (room.dir / "diag.csv").string() + "'",
                              ok_out);
  REQUIRE(ok.exit_code == 0);
  std::ifstream trajectory(room.dir / "est.tum");
  std::string line;
  int poses = 0;
  while (std::getline(trajectory, line)) poses += !line.empty() && line[0] != '#';
  CHECK(poses >= 80);

  const Outcome traj = localize(room, "--trajectory /dev/full", ok_out);
  CHECK(traj.exit_code != 0);
  CHECK_THAT(traj.stderr_text, Catch::Contains("/dev/full") && Catch::Contains("error writing"));

  const Outcome diag = localize(room, "--diagnostics /dev/full", ok_out);
  CHECK(diag.exit_code != 0);
  CHECK_THAT(diag.stderr_text, Catch::Contains("/dev/full") && Catch::Contains("error writing"));

  const Outcome summary = localize(room, "", "/dev/full");
  CHECK(summary.exit_code != 0);
  CHECK_THAT(summary.stderr_text, Catch::Contains("standard output"));
}

TEST_CASE("drl_localize refuses an inverted map before replaying and names the file") {
  const drl::test::CirclingRoomRun room =
      drl::test::circlingRoomRun("program_outputs_inverted_map");
  drl::OccupancyGrid inverted = room.world;
  for (auto& c : inverted.cells)
    c = c == drl::OccupancyGrid::kOccupied ? drl::OccupancyGrid::kFree
                                           : drl::OccupancyGrid::kOccupied;
  const std::filesystem::path map = room.dir / "inverted.yaml";
  drl::writeOccupancyGrid(inverted, map.string());
  const std::filesystem::path err = room.dir / "inverted_stderr.txt";
  const std::string exe = std::string(DRL_BINARY_DIR) + "/examples/drl_localize";
  const std::string command = "'" + exe + "' --dataset '" + (room.dir / "dataset").string() +
                              "' --map '" + map.string() + "' --initial-pose '" + room.start_pose +
                              "' --map-cache none > /dev/null 2> '" + err.string() + "'";
  const int status = std::system(command.c_str());
  std::ifstream in(err);
  std::stringstream text;
  text << in.rdbuf();
  INFO(command << "\n" << text.str());
  CHECK((WIFEXITED(status) && WEXITSTATUS(status) == 2));
  CHECK_THAT(text.str(), Catch::Contains(map.string()) &&
                             Catch::Contains("map.max_occupied_fraction") &&
                             Catch::Contains("negate"));
}

TEST_CASE("the tools' summaries lost to a full disk are an error") {
  if (!std::filesystem::exists("/dev/full")) {
    WARN("skipped: this system has no /dev/full to fail writes with");
    return;
  }
  const auto dir = drl::test::scratchDir("program_outputs_tools");
  const std::string tools = drl::test::toolsDir() + "/";
  // Before, drl_simulate wrote its dataset and exited 0 with its summary lost; drl_evaluate's
  // summary (its result) was lost the same way.
  for (const std::string& command :
       {tools + "drl_simulate --synthetic-map --duration 1 '" + (dir / "sim").string() + "'",
        tools + "drl_evaluate --help", tools + "drl_traj_to_tum --help",
        tools + "drl_simulate_depth --help", tools + "drl_compare_3d --help",
        tools + "drl_track_tilting_laser --help"}) {
    if (!std::filesystem::exists(command.substr(0, command.find(' ')))) {
      WARN("skipped (not built): " << command);
      continue;
    }
    const std::filesystem::path err = dir / "stderr.txt";
    const int status = std::system((command + " > /dev/full 2> '" + err.string() + "'").c_str());
    std::ifstream in(err);
    std::stringstream text;
    text << in.rdbuf();
    INFO(command << "\n" << text.str());
    CHECK((WIFEXITED(status) && WEXITSTATUS(status) != 0));
    CHECK_THAT(text.str(), Catch::Contains("error writing standard output"));
  }
}

}  // namespace test_program_outputs
