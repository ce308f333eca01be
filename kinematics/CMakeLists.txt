find_package(urdfdom REQUIRED)
find_package(tinyxml2 REQUIRED)  # the joints' tree checked before urdfdom reads them (urdf_io.cpp)
find_package(fcl REQUIRED)
find_package(assimp REQUIRED)

add_library(tipgrasp_kinematics
  src/hand_model.cpp
  src/forward_kinematics.cpp
  src/self_collision.cpp
  src/configuration_sampling.cpp
  src/mesh_io.cpp
  src/mesh_formats.cpp
  src/ply_format.cpp
  src/fcl_geometry.cpp
  src/urdf_io.cpp
  src/arm_model.cpp
  src/arm_inverse_kinematics.cpp
  src/opw_kinematics.cpp
  src/cell.cpp
  src/joint_trajectory.cpp
  src/fingertip_motion.cpp)
add_library(tipgrasp::kinematics ALIAS tipgrasp_kinematics)
target_include_directories(tipgrasp_kinematics PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tipgrasp_kinematics
  PUBLIC tipgrasp::core
  PRIVATE urdfdom::urdfdom_model tinyxml2::tinyxml2 fcl assimp::assimp tipgrasp_warnings)
tipgrasp_fuzzed_sources(src/mesh_io.cpp src/mesh_formats.cpp src/ply_format.cpp src/urdf_io.cpp src/hand_model.cpp
                        src/cell.cpp)

tipgrasp_precompile(tipgrasp_kinematics)
