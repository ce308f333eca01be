find_package(fcl REQUIRED)
find_package(Qhull CONFIG REQUIRED)
find_package(octomap REQUIRED)
find_package(nanoflann REQUIRED)

add_library(tipgrasp_grasping
  src/object_model.cpp
  src/object_catalog.cpp
  src/primitive_shapes.cpp
  src/grasp_quality.cpp
  src/convex_hull.cpp
  src/polygon_q1.cpp
  src/hfts.cpp
  src/hand_pose_fit.cpp
  src/grasp_validation.cpp
  src/planner.cpp
  src/hfts_search.cpp
  src/plan_cost.cpp
  src/restart_memory.cpp
  src/scene_export.cpp
  src/scene_obstacles.cpp
  src/arm_grasp_check.cpp
  src/pick_place_motion.cpp src/hand_preshape.cpp
  src/placement.cpp src/obb_tree_cache.cpp)
add_library(tipgrasp::grasping ALIAS tipgrasp_grasping)
target_include_directories(tipgrasp_grasping PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tipgrasp_grasping
  PUBLIC tipgrasp::core tipgrasp::kinematics
  PRIVATE fcl Qhull::qhull_r octomap octomath nanoflann::nanoflann tipgrasp_warnings)
tipgrasp_fuzzed_sources(src/object_model.cpp)

tipgrasp_precompile(tipgrasp_grasping)
