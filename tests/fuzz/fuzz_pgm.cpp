// libFuzzer target: the PGM reader of map_server images (drl/io/pgm_image.hpp).
#include "drl/io/pgm_image.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path path = drl::fuzz::writeInput("map.pgm", data, size);
  drl::fuzz::expectOnlyDrlErrors("readPgm", [&] { (void)drl::readPgm(path.string()); });
  return 0;
}
