# drl_add_programs(): every <name>.cpp in the calling folder becomes an installed executable
# <name>, linked with drl, drl::io, the tooling headers and CLI11 (and drl::pcl when available,
# unless the program is in DRL_PROGRAMS_WITHOUT_PCL).
# Used by tools/ and examples/ so both folders build their programs the same way.
#
# A program may have more translation units in a folder of its name (<name>/*.cpp): the parts
# that instantiate heavy templates (e.g. one Localizer type per file) then compile in parallel
# and are rebuilt alone when only one of them changes.
find_package(CLI11 CONFIG REQUIRED)

# What every program's translation units compile and link with (also for object libraries of
# program code shared by several programs or tests).
#
# Programs in DRL_PROGRAMS_NOT_RUN_BY_TESTS (set by the calling folder) link drl_warnings instead
# of drl_project_options: the test command never starts them, so they are not sanitized.
function(drl_program_settings target)
  if(target IN_LIST DRL_PROGRAMS_NOT_RUN_BY_TESTS)
    target_link_libraries(${target} PRIVATE drl_configured_plain drl_replay_plain drl_tooling drl_warnings
                                            CLI11::CLI11)
    # In the sanitized test build they are only compiled (a check that they build): at -O0,
    # which halves their compile time.
    if(DRL_SANITIZE)
      target_compile_options(${target} PRIVATE -O0 -g0)
    endif()
  else()
    target_link_libraries(${target} PRIVATE drl_configured drl_replay drl_tooling drl_project_options
                                            CLI11::CLI11)
  endif()
  # The programs' shared option and report headers (examples/program_*.hpp).
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR}/examples)
  # Programs in DRL_PROGRAMS_WITHOUT_PCL (set by the calling folder) load their PCL parts as a
  # module instead (examples/pcl_parts.hpp), so that a run without them never maps PCL.
  if(TARGET drl::pcl AND NOT target IN_LIST DRL_PROGRAMS_WITHOUT_PCL)
    target_link_libraries(${target} PRIVATE drl::pcl)
  endif()
endfunction()

function(drl_add_programs)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  foreach(source IN LISTS sources)
    get_filename_component(name ${source} NAME_WE)
    file(GLOB parts CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${name}/*.cpp)
    add_executable(${name} ${source} ${parts})
    drl_program_settings(${name})
    install(TARGETS ${name} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endforeach()
endfunction()
