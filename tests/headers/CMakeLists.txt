# Every header compiles on its own: one generated translation unit per header, including it
# alone (at -O0, where the cost is parsing the header). Adapters are checked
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
# Unused inline code is not emitted at -O0: the cost is parsing the header.
target_compile_options(drl_header_check PRIVATE -O0 -g0)
# Parsing <Eigen/Core> was half of each unit's time (2.4 of 4.3 s): it is parsed once, as a
# precompiled header. What this hides, a header that uses Eigen without including it, is caught
# by scripts/check_layers.py (the drl_layers test) instead.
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
