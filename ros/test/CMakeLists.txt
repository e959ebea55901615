# ROS tests. test_ros1: conversion, frame pairing, TF poses, priority images and markers, no
# roscore (label ros-unit).
# ros_*: a real roscore on 127.0.0.1 and a free port, started and stopped by the test script by
# PID (label ros), one at a time (RUN_SERIAL: a parallel suite once failed ros_rosbag under load).
# `make ros-test` runs both labels.

add_executable(test_ros1 conversions_test.cpp frame_assembler_test.cpp markers_test.cpp
                         tf_pose_source_test.cpp priority_input_test.cpp)
target_link_libraries(test_ros1 PRIVATE stem_ros1 GTest::gtest GTest::gtest_main)
set_target_properties(test_ros1 PROPERTIES CXX_STANDARD 17)
target_compile_definitions(test_ros1 PRIVATE STEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
stem_apply_warnings(test_ros1)
gtest_discover_tests(test_ros1 DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ros-unit TIMEOUT 120)

add_executable(bad_input_client bad_input_client.cpp)
target_link_libraries(bad_input_client PRIVATE stem_ros1 GTest::gtest)
set_target_properties(bad_input_client PROPERTIES CXX_STANDARD 17)
stem_apply_warnings(bad_input_client)

add_test(NAME ros_bad_input
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/bad_input_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
add_test(NAME ros_bad_input_tf_priority
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/bad_input_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR}
                 tf_priority)
add_test(NAME ros_mission
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/mission_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
add_test(NAME ros_tf_mission
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tf_mission_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(ros_bad_input ros_bad_input_tf_priority ros_mission ros_tf_mission
                     PROPERTIES LABELS ros TIMEOUT 180 RUN_SERIAL TRUE)
add_test(NAME ros_rosbag
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/rosbag_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(ros_rosbag PROPERTIES LABELS ros TIMEOUT 180 RUN_SERIAL TRUE)
add_test(NAME ros_launch
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/launch_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(ros_launch PROPERTIES LABELS ros TIMEOUT 180 RUN_SERIAL TRUE)
