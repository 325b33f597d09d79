#pragma once
// Include first (before any Eigen or PCL header, inside "clang-format off" so that include
// sorting cannot move it: GCC applies a diagnostic pragma only to source lines after it) in a
// program that instantiates PCL's registration templates (ICP, GICP, NDT,
// SampleConsensusPrerejective): GCC 12 reports false -Warray-bounds / -Wuse-after-free /
// -Wmaybe-uninitialized inside Eigen and PCL there, raised after inlining at the end of the
// translation unit, so neither the system-header exemption nor pragmas pushed and popped
// around the includes cover them. The pragmas below are deliberately not popped: they must
// still hold at the end of the including file. Programs only, never a library header.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Warray-bounds"
#pragma GCC diagnostic ignored "-Wuse-after-free"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
