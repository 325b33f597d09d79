// drl_localize's 6 DoF program for point-cloud maps (drl_localize_3d's runSpatial), compiled on
// its own: see examples/localize_planar.hpp.
// clang-format off
#include "localize_planar.hpp"  // first: see its note on EIGEN_MALLOC_ALREADY_ALIGNED
// clang-format on
#include "localize_3d_run.hpp"

namespace drl::examples {

int runSpatialProgram(int argc, char** argv) { return runSpatial(argc, argv); }

}  // namespace drl::examples
