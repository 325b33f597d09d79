<!-- drl_node in place of AMCL (docs/ros.md). Installed to <prefix>/share/drl/ros, with a
     package.xml and a link to the node in <prefix>/share/drl, so `roslaunch drl
     drl_node.launch` works when <prefix>/share is on ROS_PACKAGE_PATH (Debian's ROS searches
     /usr/share by itself).

     roslaunch drl drl_node.launch map_file:=/path/map.yaml scan:=/my_robot/scan
       [config_file:=/path/params.yaml] [initial_pose_x:=.. initial_pose_y:=.. initial_pose_a:=..]
     6 DoF, with a point map (its parameter file is drl_localize_3d's; the initial pose is set
     on /initialpose or with the node's ~initial_pose_z / _roll / _pitch, see docs/ros.md):
     roslaunch drl drl_node.launch map_file:=/path/map.ply cloud:=/camera/depth/points
       base_frame_id:=camera_link
-->
<launch>
  <arg name="map_file" doc="map_server yaml of the map (without it: the map topic, latched)"/>
  <arg name="config_file" default="" doc="drl parameter file (drl_localize --config's format)"/>
  <arg name="scan" default="scan" doc="the laser's topic"/>
  <arg name="cloud" default="cloud" doc="the PointCloud2 topic (with a .pcd / .ply map)"/>
  <arg name="map_publish_period" default="1.0" doc="s between updated maps on map_updated"/>
  <arg name="map_cache" default="" doc="the prepared map's cache file ('' = next to map_file, none = off)"/>
  <arg name="global_frame_id" default="map"/>
  <arg name="odom_frame_id" default="odom"/>
  <arg name="base_frame_id" default="base_footprint"/>
  <arg name="transform_tolerance" default="0.1"/>
  <arg name="initial_pose_x" default="0.0"/>
  <arg name="initial_pose_y" default="0.0"/>
  <arg name="initial_pose_a" default="0.0"/>
  <arg name="use_initial_pose" default="false" doc="start from initial_pose_* instead of the global stage"/>

  <node pkg="drl" type="drl_node" name="drl_node" output="screen">
    <remap from="scan" to="$(arg scan)"/>
    <remap from="cloud" to="$(arg cloud)"/>
    <param name="map_file" value="$(arg map_file)"/>
    <param name="config_file" value="$(arg config_file)" if="$(eval config_file != '')"/>
    <param name="global_frame_id" value="$(arg global_frame_id)"/>
    <param name="odom_frame_id" value="$(arg odom_frame_id)"/>
    <param name="base_frame_id" value="$(arg base_frame_id)"/>
    <param name="transform_tolerance" value="$(arg transform_tolerance)"/>
    <param name="map_publish_period" value="$(arg map_publish_period)"/>
    <param name="map_cache" value="$(arg map_cache)" if="$(eval map_cache != '')"/>
    <group if="$(arg use_initial_pose)">
      <param name="initial_pose_x" value="$(arg initial_pose_x)"/>
      <param name="initial_pose_y" value="$(arg initial_pose_y)"/>
      <param name="initial_pose_a" value="$(arg initial_pose_a)"/>
    </group>
  </node>
</launch>
