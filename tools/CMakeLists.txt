# Every tools/<name>.cpp is one installed command-line tool named <name>.
find_package(yaml-cpp REQUIRED)
file(GLOB drl_tool_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(source IN LISTS drl_tool_sources)
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE drl::drl drl_project_options)
  if(TARGET drl::pcl)
    target_link_libraries(${name} PRIVATE drl::pcl)
  endif()
  target_link_libraries(${name} PRIVATE yaml-cpp)
  install(TARGETS ${name} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endforeach()
# Python tools (bag conversion) are installed as they are.
install(PROGRAMS ${CMAKE_CURRENT_SOURCE_DIR}/rosbag_to_dataset DESTINATION ${CMAKE_INSTALL_BINDIR}
        OPTIONAL)
