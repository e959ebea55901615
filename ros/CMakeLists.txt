# ROS 1 adapter of stem (docs/ros.md). PkgConfig::STEM_ROS1 comes from the top-level CMakeLists.txt.
# stem_ros1: message conversion, frame pairing, TF poses and markers (no roscore needed,
# unit-tested);
# stem_node: the planner behind topics; stem_sim_node: the simulator on the same topics.

# Two language levels (planner_adapter.h says why): ROS 1's message headers do not compile as
# C++20, the planner's headers need C++20. stem_ros1_core (C++20) wraps the planner and the
# simulator behind core value types; stem_ros1 and the nodes (C++17) see only those and ROS.
add_library(stem_ros1_core STATIC src/planner_adapter.cpp src/sim_adapter.cpp)
target_include_directories(stem_ros1_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(stem_ros1_core PUBLIC stem::core PRIVATE stem::planner stem::mission stem::sim)
stem_apply_warnings(stem_ros1_core)

add_library(stem_ros1 STATIC src/conversions.cpp src/frame_assembler.cpp src/markers.cpp
                             src/tf_pose_source.cpp)
target_include_directories(stem_ros1 PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(stem_ros1 PUBLIC stem_ros1_core PkgConfig::STEM_ROS1)
set_target_properties(stem_ros1 PROPERTIES CXX_STANDARD 17)
stem_apply_warnings(stem_ros1)

add_executable(stem_node src/stem_node.cpp)
target_link_libraries(stem_node PRIVATE stem_ros1)
set_target_properties(stem_node PROPERTIES CXX_STANDARD 17)
stem_apply_warnings(stem_node)

add_executable(stem_sim_node src/stem_sim_node.cpp)
target_link_libraries(stem_sim_node PRIVATE stem_ros1 nlohmann_json::nlohmann_json)
set_target_properties(stem_sim_node PROPERTIES CXX_STANDARD 17)
stem_apply_warnings(stem_sim_node)

if(STEM_BUILD_TESTS)
  add_subdirectory(test)
endif()

# roslaunch finds the nodes through ROS_PACKAGE_PATH=<build>/ros and this package.xml; the launch
# and RViz files sit next to them (docs/ros.md).
configure_file(package.xml ${CMAKE_CURRENT_BINARY_DIR}/package.xml COPYONLY)
foreach(file launch/stem_sim.launch launch/stem_px4.launch rviz/stem.rviz)
  configure_file(${file} ${CMAKE_CURRENT_BINARY_DIR}/${file} COPYONLY)
endforeach()
