// libFuzzer target: drl's binary cloud frame of a dataset's cloud stream (drl/io/cloud_file.hpp).
#include "drl/io/cloud_file.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path path = drl::fuzz::writeInput("000000.bin", data, size);
  drl::fuzz::expectOnlyDrlErrors("readCloudFile", [&] {
    drl::PointCloud cloud;
    (void)drl::readCloudFile(path.string(), cloud);
  });
  return 0;
}
