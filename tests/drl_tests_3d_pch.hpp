// Precompiled for drl_tests_3d: drl_tests_core's set (first, kept first) and the PCL headers the 3D
// adapters use (point types, clouds, PCD/PLY files, kd-tree search).
// clang-format off
#include "drl_tests_core_pch.hpp"
// clang-format on

#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
