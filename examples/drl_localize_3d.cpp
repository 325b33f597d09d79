// drl_localize_3d: replays a dataset's depth / 3D cloud stream through the 6 DoF localization
// pipeline against a PCD / PLY map and writes the trajectory (TUM) and per-update diagnostics
// (CSV). The program lives in localize_3d_run.hpp (runSpatial) so drl_localize can dispatch to
// it for point-cloud maps.
#include "localize_3d_run.hpp"

int main(int argc, char** argv) { return drl::examples::runSpatial(argc, argv); }
