# Second implementations used as oracles by the tests and as baselines by the bench; never part of the product.
find_package(Ceres REQUIRED)
add_library(tipgrasp_test_support STATIC ceres_grasp_refinement.cpp)
target_include_directories(tipgrasp_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tipgrasp_test_support PUBLIC tipgrasp::grasping PRIVATE Ceres::ceres tipgrasp_warnings)
