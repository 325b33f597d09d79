# Every examples/<name>.cpp is one installed example program named <name>; the .cpp files in a
# folder examples/<name>/ are more translation units of it (drl_localize: one per pipeline).
# drl_localize does not link PCL: its parts that need it are the module drl_localize_pcl.so,
# loaded only by a run that needs them (examples/pcl_parts.hpp).
set(DRL_PROGRAMS_WITHOUT_PCL drl_localize)
drl_add_programs()
target_link_libraries(drl_localize PRIVATE ${CMAKE_DL_LIBS})

# The 6 DoF program (runSpatial) is compiled once and linked by drl_localize_3d, drl_localize's
# module and the tests that call it as a function (tests/test_localize_3d.cpp). The map's MLS
# smoothing (map.mls_radius) is compiled once too (shared/map_smoothing.hpp).
if(TARGET drl::pcl)
  add_library(drl_map_smoothing OBJECT shared/map_smoothing.cpp)
  drl_program_settings(drl_map_smoothing)
  target_link_libraries(drl_map_smoothing PUBLIC drl::pcl)
  add_library(drl_localize_spatial OBJECT shared/localize_spatial.cpp)
  drl_program_settings(drl_localize_spatial)
  # Position independent: the same objects go into the module.
  set_target_properties(drl_localize_spatial drl_map_smoothing
                        PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_link_libraries(drl_localize_3d PRIVATE drl_localize_spatial drl_map_smoothing)
  if(TARGET drl::octomap)  # --save-map OUT.bt / OUT.ot
    target_link_libraries(drl_localize_spatial PUBLIC drl::octomap)
    target_compile_definitions(drl_localize_spatial PRIVATE DRL_HAVE_OCTOMAP=1)
  endif()

  # drl_localize_pcl.so: next to drl_localize in the build tree, in <libdir>/drl when installed.
  add_library(drl_localize_pcl MODULE pcl_parts/entry.cpp pcl_parts/global_features.cpp)
  drl_program_settings(drl_localize_pcl)
  target_link_libraries(drl_localize_pcl PRIVATE drl_localize_spatial drl_map_smoothing)
  set_target_properties(drl_localize_pcl PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY
                                                                 ${CMAKE_CURRENT_BINARY_DIR})
  add_dependencies(drl_localize drl_localize_pcl)
  install(TARGETS drl_localize_pcl LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/drl)
endif()
file(RELATIVE_PATH drl_pcl_parts_relative_dir ${CMAKE_INSTALL_FULL_BINDIR}
     ${CMAKE_INSTALL_FULL_LIBDIR}/drl)
target_compile_definitions(drl_localize
                           PRIVATE DRL_PCL_PARTS_RELATIVE_DIR="${drl_pcl_parts_relative_dir}")

# The shortest replay program: the ready-made 3 DoF localizer, compiled in its own unit.
target_link_libraries(replay_ready_made PRIVATE drl_ready_made)

# drl_node, the ROS 1 node (examples/ros), when Debian's ROS packages were found.
if(TARGET PkgConfig::DRL_ROS)
  add_subdirectory(ros)
endif()
