// libFuzzer target: an OctoMap map file (drl/adapters/octomap_map_file.hpp), checked by drl
// and then read by OctoMap. The first byte chooses the extension (even: .bt, odd: .ot); the
// rest is the file. The expansion of pruned leaves is bounded at 200 000 points here (a file
// of a few bytes can describe a solid kilometre; the bound is what refuses it).
#include "drl/adapters/octomap_map_file.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::filesystem::path path =
      drl::fuzz::scratchDir() / ((data[0] % 2 == 0) ? "map.bt" : "map.ot");
  drl::fuzz::writeFile(path, drl::fuzz::asText(data + 1, size - 1));
  drl::fuzz::expectOnlyDrlErrors("loadOctoMapFile",
                                 [&] { (void)drl::loadOctoMapFile(path, 0.5, 200'000); });
  return 0;
}
