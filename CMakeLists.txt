cmake_minimum_required(VERSION 3.20)
project(drl VERSION 0.1.0 DESCRIPTION "Dynamic Robot Localization: header-only 3/6 DoF localization"
        LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

option(DRL_BUILD_TESTS "Build the drl tests" ${PROJECT_IS_TOP_LEVEL})
option(DRL_BUILD_EXAMPLES "Build the drl examples and tools" ${PROJECT_IS_TOP_LEVEL})
option(DRL_BUILD_BENCHMARKS "Build the drl benchmarks" ${PROJECT_IS_TOP_LEVEL})
option(DRL_WITH_PCL "Provide the drl::pcl component (PCL adapters, PCD/PLY IO)" ON)
option(DRL_WITH_OCTOMAP "Provide the drl::octomap component" ON)
option(DRL_WITH_ROS "Build drl_node when Debian's ROS 1 packages are found" ON)
set(DRL_SHARED_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared" CACHE PATH
    "Folder with the shared datasets (tests needing it skip when it is absent)")
option(DRL_SANITIZE "Build the project's own targets with ASan + UBSan" OFF)
set(DRL_BUILD_PYTHON AUTO CACHE STRING
    "Build the Python module (pybind11): AUTO when pybind11 is found, ON, OFF")
set_property(CACHE DRL_BUILD_PYTHON PROPERTY STRINGS AUTO ON OFF)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)

# --- drl::drl: the header-only core (Eigen only) -------------------------------------------
add_library(drl INTERFACE)
add_library(drl::drl ALIAS drl)
target_include_directories(drl INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                         $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(drl INTERFACE cxx_std_20)
target_link_libraries(drl INTERFACE Eigen3::Eigen)
set(drl_export_targets drl)

# --- drl::io: file formats that need a parser library (yaml-cpp: map yaml, parameter files) ---
find_package(yaml-cpp REQUIRED)
add_library(drl_io INTERFACE)
add_library(drl::io ALIAS drl_io)
set_target_properties(drl_io PROPERTIES EXPORT_NAME io)
target_link_libraries(drl_io INTERFACE drl yaml-cpp)
list(APPEND drl_export_targets drl_io)

# --- drl::pcl: adapters and IO that need PCL ------------------------------------------------
if(DRL_WITH_PCL)
  # drl needs none of PCL's VTK-based parts, and Debian's VTK configuration fails without MPI
  # development files (VTK::mpi -> MPI::MPI_C): keep VTK out of the search altogether.
  set(CMAKE_DISABLE_FIND_PACKAGE_VTK ON)
  set(DRL_PCL_COMPONENTS common io kdtree search octree filters sample_consensus features keypoints
                         registration surface)
  find_package(PCL 1.10 REQUIRED COMPONENTS ${DRL_PCL_COMPONENTS})
  string(REPLACE ";" " " DRL_PCL_COMPONENTS_STRING "${DRL_PCL_COMPONENTS}")
  add_library(drl_pcl INTERFACE)
  add_library(drl::pcl ALIAS drl_pcl)
  set_target_properties(drl_pcl PROPERTIES EXPORT_NAME pcl)
  # Every PCL library an adapter header may need (IO, kd-trees, filters, features, keypoints,
  # registration, MLS surfaces); linking one that a program does not use costs nothing.
  list(TRANSFORM DRL_PCL_COMPONENTS PREPEND pcl_ OUTPUT_VARIABLE drl_pcl_libraries)
  target_link_libraries(drl_pcl INTERFACE drl ${drl_pcl_libraries})
  list(APPEND drl_export_targets drl_pcl)
endif()

# --- drl::octomap ---------------------------------------------------------------------------
if(DRL_WITH_OCTOMAP)
  find_package(octomap REQUIRED)
  add_library(drl_octomap INTERFACE)
  add_library(drl::octomap ALIAS drl_octomap)
  set_target_properties(drl_octomap PROPERTIES EXPORT_NAME octomap)
  target_link_libraries(drl_octomap INTERFACE drl ${OCTOMAP_LIBRARIES})
  target_include_directories(drl_octomap SYSTEM INTERFACE ${OCTOMAP_INCLUDE_DIRS})
  list(APPEND drl_export_targets drl_octomap)
endif()

# --- ROS 1 for drl_node (examples/ros): Debian's roscpp, tf2 and message packages ------------
# Found, not required: without them drl_node and its test are left out. Through pkg-config:
# Debian's CMake configurations of tf2_ros and the message packages ask for catkin. Not an
# exported component: ROS 1's message headers do not compile as C++20 (they use
# std::allocator<void>::rebind), so only the node's C++17 file sees them, and drl's ROS-free
# node logic (drl/node/) is what a user's own node builds on.
if(DRL_WITH_ROS)
  find_package(PkgConfig QUIET)
  if(PKG_CONFIG_FOUND)
    pkg_check_modules(DRL_ROS QUIET IMPORTED_TARGET roscpp tf2_ros sensor_msgs nav_msgs
                      geometry_msgs diagnostic_msgs tf2_msgs)
  endif()
  if(NOT DRL_ROS_FOUND)
    message(STATUS "drl: ROS 1 development packages not found: no drl_node")
  endif()
endif()

# --- Settings for the project's own executables (never exported) --------------------------
# Warnings as errors for our code only. No -march=native: Debian's PCL is built without it and
# sharing Eigen objects across that boundary crashes (see docs/pitfalls in ARCHITECTURE).
add_library(drl_warnings INTERFACE)
target_compile_options(drl_warnings INTERFACE -Wall -Wextra -Wpedantic -Werror)
# C++20 for the project's own sources that do not link drl (the allocation counter of the tests).
target_compile_features(drl_warnings INTERFACE cxx_std_20)
# drl_project_options: what the tests and the programs they run compile with. DRL_SANITIZE adds
# ASan + UBSan there only: code the test command never runs (the benchmarks, the programs no
# test starts) links drl_warnings instead and is built, with the same warnings, unsanitized.
add_library(drl_project_options INTERFACE)
target_link_libraries(drl_project_options INTERFACE drl_warnings)
if(DRL_SANITIZE)
  # GCC 12 reports false maybe-uninitialized warnings inside the standard library when ASan
  # instruments it (e.g. std::function in Catch2's main); they are not ours to fix.
  # UBSan's vptr check (dynamic types of polymorphic objects, which drl hardly has) is left out:
  # it costs about 8 % of the compile time under both sanitizers.
  # UBSan's object-size check is left out too: it looks for accesses outside an object, which
  # ASan checks on every access anyway, and its checks kept Clang from inlining Eigen's small
  # expression functions (measured on the 2-core VM: the tests' ctest -j2 533 s with it, 338 s
  # without; drl_localize_3d's replay test 64 s, 36 s). Alignment, null and every arithmetic
  # check stay.
  target_compile_options(drl_project_options INTERFACE -fsanitize=address,undefined
                                                       -fno-sanitize=vptr,object-size
                                                       -fno-omit-frame-pointer -fno-sanitize-recover=all
                                                       $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
  target_link_options(drl_project_options INTERFACE -fsanitize=address,undefined
                      -fno-sanitize=vptr,object-size)
  # Under ASan, Eigen's aligned allocator and the plain malloc of Debian's PCL libraries must
  # agree, since PCL frees blocks drl allocated through Eigen. One setting for every
  # translation unit of an executable (it changes Eigen's inline allocation functions).
  target_compile_definitions(drl_project_options INTERFACE EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()

# --- Tooling for the project's programs and tests (never installed as headers) -------------
# Simulators, evaluation and dataset replay live under tools/include: a robot links drl::drl,
# these serve the example programs, the tools, the tests and the benchmarks.
add_library(drl_tooling INTERFACE)
target_include_directories(drl_tooling INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/tools/include)
# libpng: PNG images written by the tools (evaluation plot data, depth image previews).
find_package(PNG REQUIRED)
target_link_libraries(drl_tooling INTERFACE drl drl_io PNG::PNG)

# Tooling compiled once (tools/src) instead of in every program, test and benchmark that uses
# it, in two variants: <name> is built with what the tests are (drl_project_options, sanitized
# under DRL_SANITIZE); <name>_plain, for what is never sanitized (benchmarks, the Python module,
# the ROS node, programs no test starts), only with the warnings (an alias of <name> without
# DRL_SANITIZE). EXCLUDE_FROM_ALL: built only for the targets that link them. Position
# independent: the Python module and drl_localize's PCL module link them.
function(drl_add_tooling_library name)
  add_library(${name} STATIC EXCLUDE_FROM_ALL ${ARGN})
  target_link_libraries(${name} PUBLIC drl_tooling drl_project_options)
  set_target_properties(${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  if(DRL_SANITIZE)
    add_library(${name}_plain STATIC EXCLUDE_FROM_ALL ${ARGN})
    target_link_libraries(${name}_plain PUBLIC drl_tooling drl_warnings)
    set_target_properties(${name}_plain PROPERTIES POSITION_INDEPENDENT_CODE ON)
  else()
    add_library(${name}_plain ALIAS ${name})
  endif()
endfunction()

# The dataset reader and writer and the scan replay.
drl_add_tooling_library(drl_replay tools/src/dataset_reader.cpp tools/src/dataset_writer.cpp
                        tools/src/scan_replay.cpp)
# The configured localizers the parameter file describes (drl/pipeline/configured_*.hpp),
# for drl_localize, drl_localize_3d, the Python module, the ROS node and the tests
# (tools/include/drl/compiled).
drl_add_tooling_library(drl_configured tools/src/configured_planar_localizers.cpp
                        tools/src/configured_spatial_localizers.cpp)

# drl's ready-made localizers (drl/adapters/ready_made.hpp) compiled once for the project's
# programs, tests and benchmarks, as a user's program does it: in one translation unit (with
# drl_io: they load map_server map files).
if(DRL_BUILD_EXAMPLES OR DRL_BUILD_TESTS OR DRL_BUILD_BENCHMARKS)
  add_library(drl_ready_made OBJECT examples/shared/ready_made_localizers.cpp)
  target_link_libraries(drl_ready_made PUBLIC drl drl_io drl_project_options)
endif()

include(cmake/DrlPrograms.cmake)
if(DRL_BUILD_EXAMPLES)
  add_subdirectory(tools)
  add_subdirectory(examples)
endif()
if(NOT DRL_BUILD_PYTHON STREQUAL "OFF")
  add_subdirectory(tools/python)
endif()
if(DRL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(DRL_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()

# --- Install and export -----------------------------------------------------------------------
install(DIRECTORY include/drl DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS ${drl_export_targets} EXPORT drlTargets)
install(EXPORT drlTargets NAMESPACE drl:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/drl)
configure_package_config_file(cmake/drlConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/drlConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/drl)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/drlConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/drlConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/drlConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/drl)
