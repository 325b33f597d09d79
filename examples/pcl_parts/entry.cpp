// The one symbol drl_localize_pcl.so exports: the table of its parts (examples/pcl_parts.hpp).
// clang-format off
#include "pcl_parts.hpp"  // first: see localize_planar.hpp
// clang-format on

extern "C" __attribute__((visibility("default"))) const drl::examples::PclParts*
drl_localize_pcl_parts() {
  static const drl::examples::PclParts parts{drl::examples::kPclPartsVersion,
                                             &drl::examples::replayPlanarFeatures,
                                             &drl::examples::runSpatialProgram};
  return &parts;
}
