// Precompiled for drl_tests_pcl: drl_tests_3d's set and PCL's registration and feature headers,
// the most expensive headers of the project to parse.
// clang-format off
#include "drl_tests_3d_pch.hpp"
// clang-format on

#include <pcl/features/fpfh.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/registration/gicp.h>
#include <pcl/registration/icp.h>
#include <pcl/registration/ndt.h>
