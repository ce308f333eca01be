# ROS bag reading (rosbag_storage, sensor_msgs): catkin-style configs with variables only, add_definitions,
# C++17 headers. An object library linked into tipgrasp_perception.
find_package(rosbag_storage REQUIRED)
find_package(sensor_msgs REQUIRED)
find_package(roscpp_serialization REQUIRED)
add_library(tipgrasp_perception_rosbag OBJECT rosbag_source.cpp)
set_target_properties(tipgrasp_perception_rosbag PROPERTIES CXX_STANDARD 17 POSITION_INDEPENDENT_CODE ON)
target_include_directories(tipgrasp_perception_rosbag SYSTEM PRIVATE ${rosbag_storage_INCLUDE_DIRS}
  ${sensor_msgs_INCLUDE_DIRS} ${roscpp_serialization_INCLUDE_DIRS})
target_include_directories(tipgrasp_perception_rosbag PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../include
  $<TARGET_PROPERTY:tipgrasp::core,INTERFACE_INCLUDE_DIRECTORIES>)
target_link_libraries(tipgrasp_perception_rosbag PUBLIC ${rosbag_storage_LIBRARIES} ${roscpp_serialization_LIBRARIES}
  PRIVATE Eigen3::Eigen nlohmann_json::nlohmann_json tipgrasp_warnings)
# For tests that write bags.
set(TIPGRASP_ROSBAG_INCLUDE_DIRS ${rosbag_storage_INCLUDE_DIRS} ${sensor_msgs_INCLUDE_DIRS}
  ${roscpp_serialization_INCLUDE_DIRS} CACHE INTERNAL "ROS bag include directories")
set(TIPGRASP_ROSBAG_LIBRARIES ${rosbag_storage_LIBRARIES} ${roscpp_serialization_LIBRARIES}
  CACHE INTERNAL "ROS bag libraries")
