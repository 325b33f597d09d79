// libFuzzer target: an OctoMap map file (drl/adapters/octomap_map_file.hpp), checked by drl
// and then read by OctoMap. The first byte chooses the extension (even: .bt, odd: .ot); the
// rest is the file. The expansion of pruned leaves is bounded at 200 000 points here (a file
// of a few bytes can describe a solid kilometre; the bound is what refuses it).
#include "drl/adapters/octomap_map_file.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (const auto path = drl::fuzz::writeInputAs("map.bt", "map.ot", data, size))
    drl::fuzz::expectOnlyDrlErrors("loadOctoMapFile",
                                   [&] { (void)drl::loadOctoMapFile(*path, 0.5, 200'000); });
  return 0;
}
