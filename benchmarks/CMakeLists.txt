# Every benchmarks/bench_<name>.cpp is one Google Benchmark executable. They are built in CI and
# run by hand (scripts/run_benchmarks.sh): benchmarks measure speed, tests check correctness.
find_package(benchmark REQUIRED)
file(GLOB drl_bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(source IN LISTS drl_bench_sources)
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  # drl_warnings, not drl_project_options: benchmarks are never sanitized (the test command
  # builds them but does not run them).
  target_link_libraries(${name} PRIVATE drl_replay_plain drl_tooling drl_warnings benchmark::benchmark)
  # The sanitized test build only checks that they compile: at -O0, which is faster to compile.
  if(DRL_SANITIZE)
    target_compile_options(${name} PRIVATE -O0 -g0)
  endif()
  # Headers shared with the programs (examples/pcl_*.hpp).
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/examples)
  if(TARGET drl::pcl)
    target_link_libraries(${name} PRIVATE drl::pcl pcl_registration)
  endif()
  if(TARGET drl::octomap)
    target_link_libraries(${name} PRIVATE drl::octomap)
    target_compile_definitions(${name} PRIVATE DRL_HAVE_OCTOMAP=1)
  endif()
  target_compile_definitions(${name} PRIVATE DRL_SHARED_DIR="${DRL_SHARED_DIR}")
endforeach()
