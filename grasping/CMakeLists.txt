# tipgrasp::grasping — Object models, the Q1 metric, HFTS, the planner, hand-pose fit and grasp validation (issue #3). Until its sources land it is an interface target that fixes the module's
# place in the dependency graph (DESIGN.md): it may depend on core kinematics only.
add_library(tipgrasp_grasping INTERFACE)
add_library(tipgrasp::grasping ALIAS tipgrasp_grasping)
target_include_directories(tipgrasp_grasping INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tipgrasp_grasping INTERFACE tipgrasp::core tipgrasp::kinematics )
