# tipgrasp::perception — frame sources (PCD/PLY, RGB-D, recordings, ROS bags, OpenNI2), the simulated Kinect,
# tabletop segmentation, recognition and pose (FPFH + SampleConsensusPrerejective + ICP), the scene OctoMap.
# Depends on core and grasping (object model, scene obstacles) only (docs/design.md). PCL and OpenCV stay out of
# the public headers.
option(TIPGRASP_WITH_ROSBAG "Read ROS bags of sensor_msgs/PointCloud2 (Debian's librosbag-storage-dev)" ON)
option(TIPGRASP_WITH_OPENNI2 "Live OpenNI2 sensors through PCL's grabber (libopenni2-dev)" ON)

# Debian's PCL config pulls in VTK, whose VTK::mpi target names MPI::MPI_C: find MPI first or configure fails.
find_package(MPI QUIET COMPONENTS C)
find_package(PCL 1.13 REQUIRED COMPONENTS common io filters features kdtree search sample_consensus segmentation
  registration)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(octomap REQUIRED)
find_package(nanoflann REQUIRED)

set(_sources
  src/camera.cpp src/cloud_io.cpp src/rgbd_io.cpp src/recording.cpp src/frame_source.cpp
  src/simulated_kinect.cpp src/simulated_scenes.cpp src/segmentation.cpp src/object_recognition.cpp
  src/scene_map.cpp src/perceive.cpp src/shape_completion.cpp src/box_fit.cpp src/tracking.cpp
  src/user_models.cpp)
if(TIPGRASP_WITH_OPENNI2)
  list(APPEND _sources src/openni2_source.cpp)
else()
  list(APPEND _sources src/openni2_disabled.cpp)
endif()
if(NOT TIPGRASP_WITH_ROSBAG)
  list(APPEND _sources src/rosbag_disabled.cpp)
endif()

add_library(tipgrasp_perception ${_sources})
add_library(tipgrasp::perception ALIAS tipgrasp_perception)
target_include_directories(tipgrasp_perception PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(tipgrasp_perception SYSTEM PRIVATE ${PCL_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(tipgrasp_perception PRIVATE ${PCL_DEFINITIONS})
target_link_libraries(tipgrasp_perception
  PUBLIC tipgrasp::core tipgrasp::grasping
  PRIVATE ${PCL_LIBRARIES} nanoflann::nanoflann opencv_core opencv_imgproc opencv_imgcodecs octomap octomath tipgrasp_warnings)

# ROS configs call add_definitions and their headers need C++17: keep them in their own folder (docs/design.md "Dependencies").
if(TIPGRASP_WITH_ROSBAG)
  add_subdirectory(rosbag)
  target_link_libraries(tipgrasp_perception PRIVATE tipgrasp_perception_rosbag)
endif()

# gcc 12 at -O3 reports a false -Warray-bounds inside Eigen's SSE cross product as PCL's registration templates
# instantiate it (xmmintrin.h, a 3-float vector loaded as 4); not our code, not a real access.
# Likewise a false -Wmaybe-uninitialized inside boost::signals2 (PCL's grabber callbacks) at -O2.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(src/object_recognition.cpp PROPERTIES COMPILE_OPTIONS "-Wno-array-bounds")
  set_source_files_properties(src/openni2_source.cpp PROPERTIES COMPILE_OPTIONS "-Wno-maybe-uninitialized")
endif()
tipgrasp_fuzzed_sources(src/cloud_io.cpp src/recording.cpp src/rgbd_io.cpp)
tipgrasp_precompile(tipgrasp_perception <pcl/point_types.h> <pcl/point_cloud.h>)
