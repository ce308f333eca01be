# tipgrasp::perception — Cloud and RGB-D I/O, recordings, sensors, segmentation, pose estimation, scene OctoMap (issue #5). Until its sources land it is an interface target that fixes the module's
# place in the dependency graph (DESIGN.md): it may depend on core grasping only.
add_library(tipgrasp_perception INTERFACE)
add_library(tipgrasp::perception ALIAS tipgrasp_perception)
target_include_directories(tipgrasp_perception INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tipgrasp_perception INTERFACE tipgrasp::core tipgrasp::grasping )
