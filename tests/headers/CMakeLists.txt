# Every header compiles on its own: one generated translation unit per header, including it
# alone (syntax only: the cost is parsing the header). Adapters are checked
# with their libraries; a header that forgot an include fails here, not in a user's build.
file(GLOB_RECURSE drl_public_headers RELATIVE ${PROJECT_SOURCE_DIR}/include CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/include/drl/*.hpp)
file(GLOB_RECURSE drl_tooling_headers RELATIVE ${PROJECT_SOURCE_DIR}/tools/include CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/tools/include/drl/*.hpp)
set(drl_header_sources)
foreach(header IN LISTS drl_public_headers drl_tooling_headers)
  if(NOT TARGET drl::pcl AND header MATCHES "pcl_")
    continue()
  endif()
  if(NOT TARGET drl::octomap AND header MATCHES "octomap")
    continue()
  endif()
  # The ready-made localizers' definitions instantiate them (20 s at -O0): they compile alone
  # already, as the only include of drl_ready_made (examples/shared/ready_made_localizers.cpp).
  if(header STREQUAL "drl/adapters/ready_made_definitions.hpp")
    continue()
  endif()
  string(MAKE_C_IDENTIFIER "${header}" stem)
  set(source ${CMAKE_CURRENT_BINARY_DIR}/${stem}.cpp)
  set(content "#include \"${header}\"\n")
  if(EXISTS ${source})
    file(READ ${source} old)
  else()
    set(old "")
  endif()
  if(NOT old STREQUAL content)
    file(WRITE ${source} "${content}")
  endif()
  list(APPEND drl_header_sources ${source})
endforeach()
add_library(drl_header_check OBJECT ${drl_header_sources})
# Whether a header compiles alone is the front end's question: each unit is compiled with
# -fsyntax-only (syntax_only.sh; templates are still instantiated and every diagnostic is still
# an error), which is 18 % faster than compiling it at -O0 (measured on 21 of these units:
# 21.8 s against 26.6 s).
set_target_properties(drl_header_check PROPERTIES
                      CXX_COMPILER_LAUNCHER "sh;${CMAKE_CURRENT_SOURCE_DIR}/syntax_only.sh")
target_compile_options(drl_header_check PRIVATE -O0 -g0)
# Parsing <Eigen/Core> was half of each unit's time (2.4 of 4.3 s): it is parsed once, as a
# precompiled header. What this hides, a header that uses Eigen, or one of the standard headers
# <Eigen/Core> includes (<algorithm>, <string>, <memory>, ...), without including it, is caught
# by scripts/check_layers.py (the drl_layers test) and by cpplint (drl_header_includes, below).
# Adding the standard headers cpplint checks to this precompiled header saved nothing (median
# unit 1.26 s against 1.22 s, two fresh-clone runs): <Eigen/Core> already brings most of them.
target_precompile_headers(drl_header_check PRIVATE <Eigen/Core>)
# drl_warnings, not drl_project_options: whether a header compiles alone has nothing to do with
# the sanitizers, and their flags made this check half again as expensive.
target_link_libraries(drl_header_check PRIVATE drl_tooling drl_warnings)
if(TARGET drl::pcl)
  target_link_libraries(drl_header_check PRIVATE drl::pcl)
endif()
if(TARGET drl::octomap)
  target_link_libraries(drl_header_check PRIVATE drl::octomap)
endif()

# The standard headers each header uses are included by it (cpplint's include-what-you-use
# check: std::move needs <utility>, std::max <algorithm>, ...), which the precompiled header
# above hides from the compile check: it found 35 missing. Debian's cpplint; the test command
# installs it.
find_program(DRL_CPPLINT cpplint)
if(DRL_CPPLINT)
  set(drl_header_paths)
  foreach(header IN LISTS drl_public_headers)
    list(APPEND drl_header_paths ${PROJECT_SOURCE_DIR}/include/${header})
  endforeach()
  foreach(header IN LISTS drl_tooling_headers)
    list(APPEND drl_header_paths ${PROJECT_SOURCE_DIR}/tools/include/${header})
  endforeach()
  add_test(NAME drl_header_includes
           COMMAND ${DRL_CPPLINT} --quiet --extensions=hpp --filter=-,+build/include_what_you_use
                   ${drl_header_paths})
  # ... and it would see one that is missing (a planted header, outside include/).
  add_test(NAME drl_header_includes_catches_missing
           COMMAND ${DRL_CPPLINT} --quiet --extensions=hpp --filter=-,+build/include_what_you_use
                   ${CMAKE_CURRENT_SOURCE_DIR}/missing_std_include.hpp)
  set_tests_properties(drl_header_includes_catches_missing
                      PROPERTIES PASS_REGULAR_EXPRESSION "Add #include <utility> for move")
else()
  message(WARNING "cpplint not found: the drl_header_includes test is not run "
                  "(scripts/install_deps.sh installs it)")
endif()
