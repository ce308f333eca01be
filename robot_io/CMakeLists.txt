# tipgrasp::robot_io — The executor interface, simulated execution, hand and arm drivers and their emulators (a later issue). Until its sources land it is an interface target that fixes the module's
# place in the dependency graph (docs/design.md): it may depend on core kinematics only.
add_library(tipgrasp_robot_io INTERFACE)
add_library(tipgrasp::robot_io ALIAS tipgrasp_robot_io)
target_include_directories(tipgrasp_robot_io INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tipgrasp_robot_io INTERFACE tipgrasp::core tipgrasp::kinematics )
