# The README's C++ example, built with everything else so that it cannot rot; tests/ runs it once.
add_executable(plan_grasp plan_grasp.cpp)
target_link_libraries(plan_grasp PRIVATE tipgrasp::learning tipgrasp::grasping tipgrasp_warnings)
