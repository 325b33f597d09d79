// libFuzzer target: a PCD or PLY map (drl/adapters/pcl_io.hpp), checked by drl and then read
// by PCL. The first byte chooses the extension (even: .pcd, odd: .ply); the rest is the file.
#include "drl/adapters/pcl_io.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (const auto path = drl::fuzz::writeInputAs("map.pcd", "map.ply", data, size))
    drl::fuzz::expectOnlyDrlErrors("loadPointCloudFile",
                                   [&] { (void)drl::loadPointCloudFile(path->string()); });
  return 0;
}
