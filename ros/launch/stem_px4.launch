<!-- stem_node on a PX4 vehicle through mavros (docs/ros.md). Assumes mavros runs (px4.launch) and
     a depth camera with a segmentation node publish the topics remapped below; adjust the names to
     your drivers. The setpoints go to mavros' setpoint_position plugin; fly in OFFBOARD mode. -->
<launch>
  <arg name="method" default="stem"/>
  <arg name="config" default=""/>
  <arg name="labels_file" default=""/>
  <arg name="priorities" default="earthquake"/>

  <node pkg="stem_ros" type="stem_node" name="stem_node" output="screen">
    <param name="method" value="$(arg method)"/>
    <param name="config" value="$(arg config)"/>
    <param name="labels_file" value="$(arg labels_file)"/>
    <param name="priorities" value="$(arg priorities)"/>
    <param name="world_frame" value="map"/>
    <rosparam param="map_bounds_min">[-10.0, -10.0, -0.5]</rosparam>
    <rosparam param="map_bounds_max">[10.0, 10.0, 3.0]</rosparam>
    <rosparam param="exploration_min">[-9.5, -9.5, 0.0]</rosparam>
    <rosparam param="exploration_max">[9.5, 9.5, 2.5]</rosparam>
    <rosparam param="camera_offset_B">[0.065, 0.0, 0.065]</rosparam>
    <remap from="depth" to="/camera/aligned_depth_to_color/image_raw"/>
    <remap from="camera_info" to="/camera/aligned_depth_to_color/camera_info"/>
    <remap from="labels" to="/segmentation/labels"/>
    <remap from="odometry" to="/mavros/local_position/odom"/>
    <remap from="setpoint" to="/mavros/setpoint_position/local"/>
  </node>
</launch>
