// drl_localize's 6 DoF program for point-cloud maps (drl_localize_3d's runSpatial), compiled on
// its own: see examples/localize_planar.hpp.
#include "localize_3d_run.hpp"
#include "localize_planar.hpp"  // first: see its note on EIGEN_MALLOC_ALREADY_ALIGNED

namespace drl::examples {

int runSpatialProgram(int argc, char** argv) { return runSpatial(argc, argv); }

}  // namespace drl::examples
