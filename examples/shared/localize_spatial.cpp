// drl_localize_3d's whole program (runSpatial, examples/localize_3d_run.hpp), compiled once into
// an object library that drl_localize, drl_localize_3d and the tests link
// (examples/CMakeLists.txt).
// clang-format off
#include "localize_planar.hpp"  // first: see its note on EIGEN_MALLOC_ALREADY_ALIGNED
// clang-format on
#include "localize_3d_run.hpp"

namespace drl::examples {

int runSpatialProgram(int argc, char** argv) { return runSpatial(argc, argv); }

}  // namespace drl::examples
