# ROS bag source against bags written here with rosbag_storage (ROS configs: own folder, C++17).
find_package(rosbag_storage REQUIRED)
find_package(sensor_msgs REQUIRED)
find_package(roscpp_serialization REQUIRED)
add_executable(test_perception_rosbag test_rosbag_source.cpp)
set_target_properties(test_perception_rosbag PROPERTIES CXX_STANDARD 17)
target_include_directories(test_perception_rosbag SYSTEM PRIVATE ${rosbag_storage_INCLUDE_DIRS} ${sensor_msgs_INCLUDE_DIRS}
  ${roscpp_serialization_INCLUDE_DIRS})
target_link_libraries(test_perception_rosbag PRIVATE tipgrasp::perception ${rosbag_storage_LIBRARIES}
  ${roscpp_serialization_LIBRARIES} GTest::gtest_main tipgrasp_warnings)
tipgrasp_register_gtest(test_perception_rosbag)
