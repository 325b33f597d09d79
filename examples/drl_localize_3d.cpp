// drl_localize_3d: replays a dataset's depth / 3D cloud stream through the 6 DoF localization
// pipeline against a PCD / PLY map and writes the trajectory (TUM) and per-update diagnostics
// (CSV). The program is runSpatial (examples/localize_3d_run.hpp), compiled once in
// examples/shared/localize_spatial.cpp, so drl_localize dispatches to the same code for
// point-cloud maps.
#include "localize_planar.hpp"
#include "program_report.hpp"

int main(int argc, char** argv) {
  return drl::cli::finishStdout("drl_localize_3d", drl::examples::runSpatialProgram(argc, argv));
}
