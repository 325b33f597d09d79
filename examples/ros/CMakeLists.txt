# drl_node (ROS 1, docs/ros.md): built when Debian's ROS 1 packages were found.
#
# Two files, two standards: ROS 1's message headers do not compile as C++20 (they use
# std::allocator<void>::rebind), drl needs C++20. drl_node.cpp (ROS) is compiled as C++17 and
# sees no C++20 drl header; node_bridge.cpp (drl::PlanarNodeCore, drl::SpatialNodeCore) as C++20 and sees no ROS
# header; node_bridge.hpp, in standard-library and Eigen types and drl's plain NodeConfig, is
# all they share.
#
# The node links drl_warnings, not drl_project_options: under the sanitizers roscpp's own
# leaks at shutdown would fail every run, and its logic is tested sanitized without ROS
# (drl::PlanarNodeCore, drl::SpatialNodeCore: tests/test_node_core.cpp,
# test_spatial_node_core.cpp).
add_executable(drl_node drl_node.cpp node_bridge.cpp)
target_link_libraries(drl_node PRIVATE drl drl_io drl_configured_plain PkgConfig::DRL_ROS drl_warnings)
if(TARGET drl::pcl)  # .pcd / .ply point maps (6 DoF) are read through drl::pcl
  target_link_libraries(drl_node PRIVATE drl::pcl)
  set_source_files_properties(node_bridge.cpp PROPERTIES COMPILE_DEFINITIONS DRL_NODE_HAVE_PCL=1)
endif()
set_source_files_properties(drl_node.cpp PROPERTIES COMPILE_OPTIONS "-std=gnu++17")
# bin/ for direct starts; for roslaunch and rosrun, share/drl/ (package.xml) is the package,
# found through ROS_PACKAGE_PATH, and they look for its executables inside it (a catkin prefix
# would have them in lib/drl/, which they only search in catkin workspaces): a link there.
install(TARGETS drl_node RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES package.xml DESTINATION ${CMAKE_INSTALL_DATADIR}/drl)
install(CODE "file(CREATE_LINK ../../${CMAKE_INSTALL_BINDIR}/drl_node
                   \$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_DATADIR}/drl/drl_node SYMBOLIC)")
install(FILES drl_node.launch DESTINATION ${CMAKE_INSTALL_DATADIR}/drl/ros)
