// libFuzzer target: a map_server map yaml (drl/adapters/yaml_occupancy_grid.hpp) next to a
// valid 4 x 3 image, so that the keys, values and image modes are what is fuzzed.
#include "drl/adapters/yaml_occupancy_grid.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path& dir = drl::fuzz::scratchDir();
  static const bool image_written = [&] {
    // Free, occupied and unknown pixels (254, 0, 205) in a binary PGM.
    const unsigned char pixels[12] = {254, 0, 205, 254, 0, 0, 254, 205, 254, 254, 254, 0};
    drl::fuzz::writeFile(
        dir / "map.pgm",
        std::string("P5\n4 3\n255\n") + std::string(reinterpret_cast<const char*>(pixels), 12));
    return true;
  }();
  (void)image_written;
  const std::filesystem::path yaml = dir / "map.yaml";
  drl::fuzz::writeFile(yaml, drl::fuzz::asText(data, size));
  drl::fuzz::expectOnlyDrlErrors("loadOccupancyGrid",
                                 [&] { (void)drl::loadOccupancyGrid(yaml.string()); });
  return 0;
}
