#pragma once
// drl_localize's parts that need PCL, the 6 DoF program for point-cloud maps and the 3 DoF
// replay with the feature-based global stage, live in a module of their own,
// drl_localize_pcl.so (examples/pcl_parts/), which drl_localize loads only when a run needs
// one of them. A 3 DoF run with a grid map then never maps PCL's and VTK's libraries: they
// cost 40 MiB of resident memory and 90 ms of dynamic linking before main() on this machine
// (issue 12), far more than the localization itself.
//
// The module and the program are built together from the same sources, so the table below
// passes C++ types across the boundary; kPclPartsVersion guards against a module from another
// build being found first.
#include "localize_planar.hpp"  // first: see its note on EIGEN_MALLOC_ALREADY_ALIGNED

namespace drl::examples {

/// Bumped whenever PclParts or the types it passes change.
inline constexpr int kPclPartsVersion = 1;

/// What drl_localize_pcl.so offers (the functions of the same names in localize_planar.hpp).
struct PclParts {
  int version;
  int (*replay_planar_features)(const PlanarOptions&, const PlanarPipelineConfig&,
                                const OccupancyGrid&, const Dataset&);
  int (*run_spatial_program)(int argc, char** argv);
};

/// The module's file name and its one exported symbol, a function returning its table.
inline constexpr const char* kPclPartsFile = "drl_localize_pcl.so";
inline constexpr const char* kPclPartsSymbol = "drl_localize_pcl_parts";

}  // namespace drl::examples

extern "C" const drl::examples::PclParts* drl_localize_pcl_parts();
