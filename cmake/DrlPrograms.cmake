# drl_add_programs(): every <name>.cpp in the calling folder becomes an installed executable
# <name>, linked with drl (and drl::pcl when available) and yaml-cpp. Used by tools/ and
# examples/ so both folders build their programs the same way.
function(drl_add_programs)
  find_package(yaml-cpp REQUIRED)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  foreach(source IN LISTS sources)
    get_filename_component(name ${source} NAME_WE)
    add_executable(${name} ${source})
    target_link_libraries(${name} PRIVATE drl::drl drl_project_options yaml-cpp)
    if(TARGET drl::pcl)
      target_link_libraries(${name} PRIVATE drl::pcl)
    endif()
    install(TARGETS ${name} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endforeach()
endfunction()
