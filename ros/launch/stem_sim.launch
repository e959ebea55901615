<!-- The whole search loop over ROS: stem_sim_node (built-in simulator, lock-step) + stem_node
     (planner) + optionally RViz. Run from the build tree (docs/ros.md):
       ROS_PACKAGE_PATH=$PWD/build/release/ros roslaunch build/release/ros/launch/stem_sim.launch
     For a real vehicle start stem_node alone (stem_px4.launch shows the remaps). -->
<launch>
  <arg name="scene" default="earthquake"/>
  <arg name="method" default="stem"/>
  <arg name="config" default=""/>
  <arg name="seed" default="0"/>
  <arg name="stop_on_target" default="false"/>
  <arg name="time_limit" default="0"/>
  <arg name="lockstep" default="true"/>
  <arg name="rviz" default="false"/>
  <arg name="result_file" default=""/>
  <!-- odometry or tf: how the body pose goes from the simulator to stem_node -->
  <arg name="pose_source" default="odometry"/>

  <param name="/use_sim_time" value="true"/>

  <node pkg="stem_ros" type="stem_node" name="stem_node" output="screen" required="true">
    <param name="scene" value="$(arg scene)"/>
    <param name="method" value="$(arg method)"/>
    <param name="config" value="$(arg config)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="stop_on_target" value="$(arg stop_on_target)"/>
    <param name="pose_source" value="$(arg pose_source)"/>
  </node>

  <node pkg="stem_ros" type="stem_sim_node" name="stem_sim_node" output="screen" required="true">
    <param name="scene" value="$(arg scene)"/>
    <param name="method" value="$(arg method)"/>
    <param name="config" value="$(arg config)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="stop_on_target" value="$(arg stop_on_target)"/>
    <param name="time_limit" value="$(arg time_limit)"/>
    <param name="lockstep" value="$(arg lockstep)"/>
    <param name="result_file" value="$(arg result_file)"/>
    <param name="publish_tf" value="$(eval arg('pose_source') == 'tf')"/>
    <param name="publish_odometry" value="$(eval arg('pose_source') != 'tf')"/>
  </node>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(dirname)/../rviz/stem.rviz"/>
</launch>
