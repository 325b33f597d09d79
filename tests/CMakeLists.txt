# Every tests/test_<name>.cpp is one Catch2 v2 executable sharing one precompiled Catch main;
# each TEST_CASE is registered with ctest by catch_discover_tests.
find_package(Catch2 2 REQUIRED)
include(Catch)

add_library(drl_catch_main OBJECT catch_main.cpp)
target_link_libraries(drl_catch_main PUBLIC Catch2::Catch2 drl_project_options)

file(GLOB drl_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(source IN LISTS drl_test_sources)
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE drl_tooling drl_project_options drl_catch_main)
  if(TARGET drl::pcl)
    target_link_libraries(${name} PRIVATE drl::pcl)
    target_compile_definitions(${name} PRIVATE DRL_HAVE_PCL=1)
  endif()
  # Real recordings live outside the repository; tests needing them skip when it is absent.
  target_compile_definitions(${name} PRIVATE DRL_SHARED_DIR="${DRL_SHARED_DIR}"
                                             DRL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             DRL_BINARY_DIR="${PROJECT_BINARY_DIR}")
  catch_discover_tests(${name} TEST_PREFIX "${name}: " WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
                       PROPERTIES ENVIRONMENT "DRL_TOOLS_DIR=${PROJECT_BINARY_DIR}/tools")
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
