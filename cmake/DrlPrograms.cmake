# drl_add_programs(): every <name>.cpp in the calling folder becomes an installed executable
# <name>, linked with drl, drl::io and the tooling headers (and drl::pcl when available). Used by tools/ and
# examples/ so both folders build their programs the same way.
function(drl_add_programs)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  foreach(source IN LISTS sources)
    get_filename_component(name ${source} NAME_WE)
    add_executable(${name} ${source})
    target_link_libraries(${name} PRIVATE drl_tooling drl_project_options)
    if(TARGET drl::pcl)
      target_link_libraries(${name} PRIVATE drl::pcl)
    endif()
    install(TARGETS ${name} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endforeach()
endfunction()
