# ROS 1 adapter of stem (docs/ros.md). PkgConfig::STEM_ROS1 comes from the top-level CMakeLists.txt.
# stem_ros1: message conversion, frame pairing and markers (no roscore needed, unit-tested);
# stem_node: the planner behind topics; stem_sim_node: the simulator on the same topics.

add_library(stem_ros1 STATIC src/conversions.cpp src/frame_assembler.cpp src/markers.cpp)
target_include_directories(stem_ros1 PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(stem_ros1 PUBLIC stem::planner PkgConfig::STEM_ROS1)
stem_apply_warnings(stem_ros1)

add_executable(stem_node src/stem_node.cpp)
target_link_libraries(stem_node PRIVATE stem_ros1 stem::sim)
stem_apply_warnings(stem_node)

add_executable(stem_sim_node src/stem_sim_node.cpp)
target_link_libraries(stem_sim_node PRIVATE stem_ros1 stem::mission nlohmann_json::nlohmann_json)
stem_apply_warnings(stem_sim_node)

if(STEM_BUILD_TESTS)
  add_subdirectory(test)
endif()
