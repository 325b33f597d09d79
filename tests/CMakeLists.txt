# Tests are grouped into a few Catch2 v2 executables by what they compile: PCL's headers and
# libraries are parsed and linked once per group instead of once per test file, and each group
# shares one precompiled header of its heavy includes. Every TEST_CASE is registered with ctest
# by catch_discover_tests as "<group>: <test case>". A new tests/test_<name>.cpp joins
# drl_tests_core unless it is listed in a PCL group below.
find_package(Catch2 2 REQUIRED)
include(Catch)

add_library(drl_catch_main OBJECT catch_main.cpp allocation_counter.cpp)
target_link_libraries(drl_catch_main PUBLIC Catch2::Catch2 drl drl_project_options)
# Catch2's main is a minute of compiling under the sanitizers and none of it is drl's code:
# it is compiled without them (and unoptimised; an uninstrumented unit links into a
# sanitized executable).
set_source_files_properties(catch_main.cpp PROPERTIES COMPILE_OPTIONS "-fno-sanitize=all;-O0")

# Tests that include PCL's adapters (point clouds, PCD/PLY files, filters, MLS).
set(drl_tests_3d_sources test_depth_simulation.cpp test_filters_3d.cpp test_localize_3d.cpp
                         test_maps.cpp test_registration_3d.cpp test_ship_tilting_laser.cpp
                         test_point_types.cpp test_spatial_tracking.cpp)
# Tests of PCL's registration, keypoint and descriptor templates (16-34 s per file to compile).
set(drl_tests_pcl_sources test_feature_global_3d.cpp test_pcl_global.cpp
                          test_pcl_registration_3d.cpp)
# With GCC, test_pcl_registration_3d.cpp must include drl's PCL registration adapters before
# Eigen (their pragmas silence GCC 12's false warnings in PCL's registration templates, which
# only work ahead of the first Eigen line): no precompiled header in front of it. Clang (the
# sanitized test build) does not warn there.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(test_pcl_registration_3d.cpp PROPERTIES SKIP_PRECOMPILE_HEADERS ON
                                                                  SKIP_UNITY_BUILD_INCLUSION ON)
endif()
# test_policies.cpp declares its policies at namespace scope, as docs/architecture.md quotes
# them: it compiles alone.
set_source_files_properties(test_policies.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
file(GLOB drl_all_test_sources RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
set(drl_tests_core_sources ${drl_all_test_sources})
list(REMOVE_ITEM drl_tests_core_sources ${drl_tests_3d_sources} ${drl_tests_pcl_sources})
if(NOT TARGET drl::pcl)
  list(APPEND drl_tests_core_sources ${drl_tests_3d_sources})  # they skip their PCL parts
  set(drl_test_groups drl_tests_core)
else()
  set(drl_test_groups drl_tests_core drl_tests_3d drl_tests_pcl)
endif()

foreach(group IN LISTS drl_test_groups)
  add_executable(${group} ${${group}_sources})
  target_link_libraries(${group} PRIVATE drl_configured drl_replay drl_tooling drl_project_options drl_catch_main
                                          drl_ready_made)
  if(NOT group STREQUAL "drl_tests_core")
    target_link_libraries(${group} PRIVATE drl::pcl)
    target_compile_definitions(${group} PRIVATE DRL_HAVE_PCL=1)
  endif()
  if(TARGET drl::octomap)
    target_link_libraries(${group} PRIVATE drl::octomap)
    target_compile_definitions(${group} PRIVATE DRL_HAVE_OCTOMAP=1)
  endif()
  # Real recordings live outside the repository; tests needing them skip when it is absent.
  target_compile_definitions(${group} PRIVATE DRL_SHARED_DIR="${DRL_SHARED_DIR}"
                                              DRL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                              DRL_BINARY_DIR="${PROJECT_BINARY_DIR}")
  target_precompile_headers(${group} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/${group}_pch.hpp)
  # Unity build: a group's test files compile together in one translation unit, so the
  # templates and inline functions they share (localizers, registrations, dataset readers,
  # simulators) are compiled once per unit instead of once per file. Most of a unit's cost is
  # that shared code: under ASan + UBSan (measured on the 2-core VM, one unit at a time) four
  # files took 78-100 s, eight 112 s, fourteen 142 s against 300 s in four units of four.
  # drl_tests_core is split in two units, one per core; the smaller groups are one unit each.
  # Each file keeps its helpers apart by putting everything after its includes in a namespace
  # named after the file (test_<name>).
  list(LENGTH ${group}_sources sources_in_group)
  if(group STREQUAL "drl_tests_core")
    math(EXPR batch_size "(${sources_in_group} + 1) / 2")
  else()
    set(batch_size ${sources_in_group})
  endif()
  set_target_properties(${group} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE ${batch_size})
  # A test name ctest cannot pass back to Catch (a ';' splits it) would match no test case
  # and pass without running: that is a failure.
  catch_discover_tests(${group} TEST_PREFIX "${group}: " WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
                       PROPERTIES ENVIRONMENT "DRL_TOOLS_DIR=${PROJECT_BINARY_DIR}/tools"
                                  FAIL_REGULAR_EXPRESSION "No test cases matched")
endforeach()
# test_localize_3d calls the 6 DoF program as a function: the object code drl_localize links.
# MLS (the map's smoothing, tested in test_filters_3d) in its one unit: see
# examples/shared/map_smoothing.hpp.
if(TARGET drl_localize_spatial)
  target_link_libraries(drl_tests_3d PRIVATE drl_localize_spatial drl_map_smoothing CLI11::CLI11)
endif()
# The programs the tests run (through DRL_TOOLS_DIR / DRL_BINARY_DIR) are built with them.
add_custom_target(drl_tests)
add_dependencies(drl_tests ${drl_test_groups})
foreach(program drl_simulate drl_simulate_depth drl_evaluate drl_localize drl_localize_3d
                drl_track_tilting_laser drl_traj_to_tum)
  if(TARGET ${program})
    add_dependencies(drl_tests ${program})
  endif()
endforeach()

# Layers point down only (scripts/check_layers.py); the check must also catch a planted
# back-edge, so it is run once on a copy of the tree with one.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME drl_layers COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/scripts/check_layers.py
                                 ${PROJECT_SOURCE_DIR})
add_test(NAME drl_layers_catch_back_edge
         COMMAND ${CMAKE_COMMAND} -DPYTHON=${Python3_EXECUTABLE} -DSOURCE=${PROJECT_SOURCE_DIR}
                 -DSCRATCH=${CMAKE_CURRENT_BINARY_DIR}/planted_back_edge
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/plant_back_edge.cmake)
add_subdirectory(headers)
add_subdirectory(compile_fail)
add_subdirectory(fuzz)

# The installed package must be usable from another project: install into a scratch prefix and
# configure + build tests/consumer against it.
add_test(NAME drl_install_for_consumer
         COMMAND ${CMAKE_COMMAND} --install ${PROJECT_BINARY_DIR} --prefix
                 ${PROJECT_BINARY_DIR}/consumer_prefix)
set_tests_properties(drl_install_for_consumer PROPERTIES FIXTURES_SETUP drl_installed)
add_test(NAME drl_consumer_project
         COMMAND ${CMAKE_CTEST_COMMAND} --build-and-test ${CMAKE_CURRENT_SOURCE_DIR}/consumer
                 ${PROJECT_BINARY_DIR}/consumer_build --build-generator ${CMAKE_GENERATOR}
                 --build-options -DCMAKE_PREFIX_PATH=${PROJECT_BINARY_DIR}/consumer_prefix
                 -DCMAKE_BUILD_TYPE=Release
                 --test-command consumer_app)
set_tests_properties(drl_consumer_project PROPERTIES FIXTURES_REQUIRED drl_installed)
# The installed drl_localize finds its PCL module (examples/pcl_parts.hpp) in <libdir>/drl: the
# 6 DoF program's help, printed for a point-cloud map, is in the module.
if(TARGET drl_localize_pcl)
  add_test(NAME drl_installed_localize_finds_its_module
           COMMAND ${PROJECT_BINARY_DIR}/consumer_prefix/${CMAKE_INSTALL_BINDIR}/drl_localize
                   --map any.ply --help)
  set_tests_properties(drl_installed_localize_finds_its_module PROPERTIES
                       FIXTURES_REQUIRED drl_installed
                       PASS_REGULAR_EXPRESSION "6 DoF localization pipeline against a point map")
endif()

# The Python module's tests (pytest, tests/python), one ctest entry per file so they run in
# parallel with the rest. They import the module from the build tree; the last one imports the
# installed module from the consumer prefix.
if(TARGET drl_python)
  file(GLOB drl_python_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/python/test_*.py)
  set(drl_python_env
      "PYTHONPATH=${DRL_PYTHON_MODULE_DIR}" "PYTHONDONTWRITEBYTECODE=1"
      "DRL_SOURCE_DIR=${PROJECT_SOURCE_DIR}" "DRL_SHARED_DIR=${DRL_SHARED_DIR}")
  if(TARGET drl_localize)
    list(APPEND drl_python_env "DRL_LOCALIZE=$<TARGET_FILE:drl_localize>")
    add_dependencies(drl_tests drl_localize)
  endif()
  add_dependencies(drl_tests drl_python)
  foreach(test_file IN LISTS drl_python_tests)
    get_filename_component(stem ${test_file} NAME_WE)
    add_test(NAME "python: ${stem}"
             COMMAND ${DRL_PYTHON_EXECUTABLE} -m pytest -q -rs -p no:cacheprovider
                     --basetemp=${CMAKE_CURRENT_BINARY_DIR}/python_scratch_${stem} ${test_file}
             WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/python)
    set_tests_properties("python: ${stem}" PROPERTIES ENVIRONMENT "${drl_python_env}")
  endforeach()
  add_test(NAME "python: installed module"
           COMMAND ${CMAKE_COMMAND} -E env
                   "PYTHONPATH=${PROJECT_BINARY_DIR}/consumer_prefix/${DRL_PYTHON_INSTALL_DIR}"
                   PYTHONDONTWRITEBYTECODE=1 ${DRL_PYTHON_EXECUTABLE} -c
                   "import drl, os, sys; p = os.path.realpath(drl.__file__); sys.exit(0 if p.startswith(os.path.realpath(sys.argv[1])) and hasattr(drl, 'PlanarLocalizer') else 'drl imported from ' + p)"
                   ${PROJECT_BINARY_DIR}/consumer_prefix)
  set_tests_properties("python: installed module" PROPERTIES FIXTURES_REQUIRED drl_installed)
endif()

# A real ROS 1 graph (tests/ros/test_ros_graph.py): roscore, drl_node, rosbag play of the
# Jarvis bag, scored against drl_localize. Skipped (exit 77, with a message) without ROS's
# tools or the shared datasets. rospy belongs to Debian's interpreter.
if(TARGET drl_node AND TARGET drl_localize)
  if(EXISTS /usr/bin/python3)
    set(drl_ros_python /usr/bin/python3)
  else()
    set(drl_ros_python ${Python3_EXECUTABLE})
  endif()
  add_test(NAME "ros: drl_node on the Jarvis bag"
           COMMAND ${drl_ros_python} ${CMAKE_CURRENT_SOURCE_DIR}/ros/test_ros_graph.py
                   $<TARGET_FILE:drl_node> $<TARGET_FILE:drl_localize> ${PROJECT_SOURCE_DIR}
                   ${DRL_SHARED_DIR} ${CMAKE_CURRENT_BINARY_DIR}/ros_graph)
  # COST: started first (ctest runs the costliest first), so that its 40 s of mostly waiting on
  # the bag's real-time playback overlap the CPU-bound tests (scripts/run_tests.sh runs one
  # test more than cores) instead of being the suite's tail.
  set_tests_properties("ros: drl_node on the Jarvis bag" PROPERTIES SKIP_RETURN_CODE 77
                       TIMEOUT 900 ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1" COST 1000)
  add_dependencies(drl_tests drl_node)
endif()
# The same in 6 DoF (tests/ros/test_ros_graph_3d.py): simulated depth clouds as PointCloud2 on
# simulated time, scored against drl_localize_3d; the updated map on map_updated.
if(TARGET drl_node AND TARGET drl_localize_3d AND TARGET drl_simulate_depth)
  add_test(NAME "ros: drl_node on simulated depth clouds (6 DoF)"
           COMMAND ${drl_ros_python} ${CMAKE_CURRENT_SOURCE_DIR}/ros/test_ros_graph_3d.py
                   $<TARGET_FILE:drl_node> $<TARGET_FILE:drl_localize_3d>
                   $<TARGET_FILE:drl_simulate_depth> ${DRL_SHARED_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/ros_graph_3d)
  set_tests_properties("ros: drl_node on simulated depth clouds (6 DoF)" PROPERTIES
                       SKIP_RETURN_CODE 77 TIMEOUT 900
                       ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1")
endif()

# The installed launch file resolves the installed node through ROS_PACKAGE_PATH, as
# `roslaunch drl drl_node.launch` does for a user (roslaunch --args prints the command line).
find_program(DRL_ROSLAUNCH roslaunch)
if(TARGET drl_node AND DRL_ROSLAUNCH)
  add_test(NAME "ros: roslaunch finds the installed drl_node"
           COMMAND ${CMAKE_COMMAND} -E env
                   "ROS_PACKAGE_PATH=${PROJECT_BINARY_DIR}/consumer_prefix/${CMAKE_INSTALL_DATADIR}"
                   "ROS_HOME=${CMAKE_CURRENT_BINARY_DIR}/ros_home"
                   ${DRL_ROSLAUNCH} --args drl_node
                   ${PROJECT_BINARY_DIR}/consumer_prefix/${CMAKE_INSTALL_DATADIR}/drl/ros/drl_node.launch
                   map_file:=/any/map.yaml scan:=/front_laser/scan)
  set_tests_properties("ros: roslaunch finds the installed drl_node" PROPERTIES
                       FIXTURES_REQUIRED drl_installed
                       PASS_REGULAR_EXPRESSION "consumer_prefix/.*drl/drl_node scan:=/front_laser/scan")
endif()
