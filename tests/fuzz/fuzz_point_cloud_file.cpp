// libFuzzer target: a PCD or PLY map (drl/adapters/pcl_io.hpp), checked by drl and then read
// by PCL. The first byte chooses the extension (even: .pcd, odd: .ply); the rest is the file.
#include "drl/adapters/pcl_io.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::filesystem::path path =
      drl::fuzz::scratchDir() / ((data[0] % 2 == 0) ? "map.pcd" : "map.ply");
  drl::fuzz::writeFile(path, drl::fuzz::asText(data + 1, size - 1));
  drl::fuzz::expectOnlyDrlErrors("loadPointCloudFile",
                                 [&] { (void)drl::loadPointCloudFile(path.string()); });
  return 0;
}
