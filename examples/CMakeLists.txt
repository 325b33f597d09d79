# Every examples/<name>.cpp is one installed example program named <name>; the .cpp files in a
# folder examples/<name>/ are more translation units of it (drl_localize: one per pipeline).
drl_add_programs()

# The 6 DoF program (runSpatial) is compiled once and linked by drl_localize (for .pcd / .ply
# maps), drl_localize_3d and the tests that call it as a function (tests/test_localize_3d.cpp).
# The map's MLS smoothing (map.mls_radius) is compiled once too (shared/map_smoothing.hpp).
if(TARGET drl::pcl)
  add_library(drl_map_smoothing OBJECT shared/map_smoothing.cpp)
  drl_program_settings(drl_map_smoothing)
  target_link_libraries(drl_map_smoothing PUBLIC drl::pcl)
  add_library(drl_localize_spatial OBJECT shared/localize_spatial.cpp)
  drl_program_settings(drl_localize_spatial)
  foreach(program drl_localize drl_localize_3d)
    target_link_libraries(${program} PRIVATE drl_localize_spatial drl_map_smoothing)
  endforeach()
  if(TARGET drl::octomap)  # --save-map OUT.bt / OUT.ot
    target_link_libraries(drl_localize_spatial PUBLIC drl::octomap)
    target_compile_definitions(drl_localize_spatial PRIVATE DRL_HAVE_OCTOMAP=1)
  endif()
endif()

# The shortest replay program: the ready-made 3 DoF localizer, compiled in its own unit.
target_link_libraries(replay_ready_made PRIVATE drl_ready_made)

# drl_node, the ROS 1 node (examples/ros), when Debian's ROS packages were found.
if(TARGET PkgConfig::DRL_ROS)
  add_subdirectory(ros)
endif()
