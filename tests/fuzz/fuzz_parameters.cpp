// libFuzzer target: a parameter file, read as the 3 DoF and as the 6 DoF pipeline's
// (drl/adapters/yaml_config.hpp, yaml_spatial_config.hpp).
#include "drl/adapters/yaml_config.hpp"
#include "drl/adapters/yaml_spatial_config.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path path = drl::fuzz::writeInput("parameters.yaml", data, size);
  drl::fuzz::expectOnlyDrlErrors("loadPlanarConfig", [&] {
    drl::PlanarPipelineConfig config;
    drl::loadPlanarConfig(path.string(), config);
  });
  drl::fuzz::expectOnlyDrlErrors("loadSpatialConfig", [&] {
    drl::SpatialPipelineConfig config;
    drl::loadSpatialConfig(path.string(), config);
  });
  return 0;
}
