# libFuzzer targets, one per reader of user files (docs/testing.md, "Fuzzing"). They need
# Clang's libFuzzer, so they exist in the sanitized build only (scripts/run_tests.sh), where
# each one runs a fixed number of inputs from its committed seed corpus (corpus/<target>) as a
# ctest; scripts/fuzz.sh runs them for longer. A crash, a leak, a hang (-timeout), an
# allocation over the -rss_limit_mb, or an exception other than drl::Error fails the test, and
# libFuzzer saves the input in the build's tests/fuzz/runs/<target>/ (crash-*, oom-*, ...).
if(NOT DRL_SANITIZE OR NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  return()
endif()

# target name -> what it links beyond drl_io
set(drl_fuzz_targets fuzz_pgm fuzz_map_yaml fuzz_cloud_file fuzz_tum_trajectory fuzz_parameters
                     fuzz_dataset)
if(TARGET drl::pcl)
  list(APPEND drl_fuzz_targets fuzz_point_cloud_file)
endif()
if(TARGET drl::octomap)
  list(APPEND drl_fuzz_targets fuzz_octomap_file)
endif()

# Inputs per ctest run: a fixed count (with a fixed seed) rather than a time, so the test does
# the same work on every machine. 3-6 s each under the sanitizers on the 2-core VM.
set(drl_fuzz_runs_fuzz_pgm 20000)
set(drl_fuzz_runs_fuzz_map_yaml 10000)
set(drl_fuzz_runs_fuzz_cloud_file 20000)
set(drl_fuzz_runs_fuzz_tum_trajectory 20000)
set(drl_fuzz_runs_fuzz_parameters 4000)
set(drl_fuzz_runs_fuzz_dataset 1500)
set(drl_fuzz_runs_fuzz_point_cloud_file 10000)
set(drl_fuzz_runs_fuzz_octomap_file 20000)

foreach(target IN LISTS drl_fuzz_targets)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE drl_io drl_replay drl_tooling drl_project_options)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  if(target STREQUAL "fuzz_point_cloud_file")
    target_link_libraries(${target} PRIVATE drl::pcl)
  elseif(target STREQUAL "fuzz_octomap_file")
    target_link_libraries(${target} PRIVATE drl::octomap)
  elseif(target STREQUAL "fuzz_dataset")
    # The reader compiled into the target itself, so that libFuzzer's coverage instrumentation
    # sees it (drl_replay's copy is then never pulled from the archive).
    target_sources(${target} PRIVATE ${PROJECT_SOURCE_DIR}/tools/src/dataset_reader.cpp)
  endif()
  # Seed directories, '|'-separated: the committed corpus, plus the parameter files the
  # project ships for the parameter reader (read only; libFuzzer writes to the scratch corpus).
  set(seeds ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target})
  if(target STREQUAL "fuzz_parameters")
    string(APPEND seeds "|${PROJECT_SOURCE_DIR}/examples/config")
  endif()
  add_test(NAME "fuzz: ${target}"
           COMMAND ${CMAKE_COMMAND} -DFUZZER=$<TARGET_FILE:${target}> "-DSEEDS=${seeds}"
                   -DWORK=${CMAKE_CURRENT_BINARY_DIR}/runs/${target}
                   -DRUNS=${drl_fuzz_runs_${target}}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz_target.cmake)
endforeach()
