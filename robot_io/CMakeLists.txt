# tipgrasp::robot_io — the executor interface and simulated execution in MuJoCo; the hand and arm drivers
# follow (a later issue). Depends on core, kinematics, grasping (docs/design.md).
find_package(mujoco 2.2 REQUIRED)
add_library(tipgrasp_robot_io
  src/mjcf_scene.cpp
  src/mujoco_executor.cpp)
add_library(tipgrasp::robot_io ALIAS tipgrasp_robot_io)
target_include_directories(tipgrasp_robot_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tipgrasp_robot_io PUBLIC tipgrasp::core tipgrasp::kinematics tipgrasp::grasping
                      PRIVATE mujoco::mujoco tipgrasp_warnings)
