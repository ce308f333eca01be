# Orocos KDL oracle. kdl_parser's catkin-style config exposes variables only and calls add_definitions.
find_package(orocos_kdl REQUIRED)
find_package(kdl_parser REQUIRED)
find_package(urdfdom REQUIRED)

add_executable(test_kinematics_kdl test_fk_against_kdl.cpp test_arm_against_kdl.cpp)
set_target_properties(test_kinematics_kdl PROPERTIES CXX_STANDARD 17)
target_include_directories(test_kinematics_kdl SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS} ${kdl_parser_INCLUDE_DIRS})
target_link_libraries(test_kinematics_kdl PRIVATE tipgrasp::kinematics ${kdl_parser_LIBRARIES} ${orocos_kdl_LIBRARIES}
  urdfdom::urdfdom_model GTest::gtest_main tipgrasp_warnings)
target_compile_definitions(test_kinematics_kdl PRIVATE TIPGRASP_DATA_DIR="${TIPGRASP_DATA_DIR}"
  TIPGRASP_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../../data")
tipgrasp_register_gtest(test_kinematics_kdl)
