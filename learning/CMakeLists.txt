# tipgrasp::learning — GMM, regression forest, heuristics R and R*, dreaming, the memory store (issue #4). Until its sources land it is an interface target that fixes the module's
# place in the dependency graph (DESIGN.md): it may depend on core kinematics grasping only.
add_library(tipgrasp_learning INTERFACE)
add_library(tipgrasp::learning ALIAS tipgrasp_learning)
target_include_directories(tipgrasp_learning INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tipgrasp_learning INTERFACE tipgrasp::core tipgrasp::kinematics tipgrasp::grasping )
