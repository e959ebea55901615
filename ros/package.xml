<?xml version="1.0"?>
<!-- Lets roslaunch find stem_node and stem_sim_node: CMake copies this file next to them in the
     build tree (build/<preset>/ros), which goes on ROS_PACKAGE_PATH (docs/ros.md). Not a catkin
     package; stem is built with plain CMake. -->
<package format="2">
  <name>stem_ros</name>
  <version>0.1.0</version>
  <description>ROS 1 nodes of stem: semantic target search planner and its simulator</description>
  <maintainer email="stem@example.invalid">stem</maintainer>
  <license>BSD-3-Clause</license>
</package>
