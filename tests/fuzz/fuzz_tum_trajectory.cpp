// libFuzzer target: a TUM trajectory file (tools/include/drl/replay/tum_trajectory.hpp), the
// ground truth and --trajectory format.
#include "drl/replay/tum_trajectory.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path path = drl::fuzz::writeInput("trajectory.tum", data, size);
  drl::fuzz::expectOnlyDrlErrors("readTumTrajectory",
                                 [&] { (void)drl::readTumTrajectory(path.string()); });
  return 0;
}
