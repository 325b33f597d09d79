<?xml version="1.0"?>
<!-- Lets roslaunch and rosrun find drl_node (installed as <prefix>/lib/drl/drl_node); drl itself
     is built with plain CMake, not catkin. -->
<package format="2">
  <name>drl</name>
  <version>0.1.0</version>
  <description>Dynamic Robot Localization: 3 DoF localization node (drl_node)</description>
  <maintainer email="drl@example.org">drl developers</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>cmake</buildtool_depend>
  <depend>roscpp</depend>
  <depend>tf2_ros</depend>
  <depend>sensor_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>tf2_msgs</depend>
</package>
