find_package(GTest REQUIRED)
find_package(Threads REQUIRED)
find_package(TBB REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(assimp REQUIRED)
include(GoogleTest)

# How ctest runs a test program: each test case in its own process (TIPGRASP_TEST_SHARDS 0, the default: one
# ctest entry per test), or the program in N gtest shards (GTEST_TOTAL_SHARDS), each process computing its
# fixtures once for all of its tests (the sanitizer preset: bench/results/2026-12-23-sanitizer-shards).
set(TIPGRASP_TEST_SHARDS 0 CACHE STRING "0: one ctest entry per test case; N > 0: each test program in N shards")
function(tipgrasp_register_gtest name)
  if(TIPGRASP_TEST_SHARDS GREATER 0)
    math(EXPR last "${TIPGRASP_TEST_SHARDS} - 1")
    foreach(k RANGE ${last})
      add_test(NAME ${name}.shard${k} COMMAND ${name})
      set_tests_properties(${name}.shard${k} PROPERTIES TIMEOUT 3000
        ENVIRONMENT "GTEST_TOTAL_SHARDS=${TIPGRASP_TEST_SHARDS};GTEST_SHARD_INDEX=${k}")
    endforeach()
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
  endif()
endfunction()

# tipgrasp_add_test(<name> SOURCES ... LIBS ...)
function(tipgrasp_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main tipgrasp_warnings)
  target_compile_definitions(${name} PRIVATE
    TIPGRASP_DATA_DIR="${TIPGRASP_DATA_DIR}"
    TIPGRASP_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
  tipgrasp_register_gtest(${name})
  tipgrasp_precompile(${name} <gtest/gtest.h>)
endfunction()

tipgrasp_add_test(test_core
  SOURCES core/test_grasp_code.cpp core/test_rng.cpp core/test_json.cpp core/test_file_io.cpp
  LIBS tipgrasp::core)

tipgrasp_add_test(test_kinematics
  SOURCES kinematics/test_hand_model.cpp kinematics/test_forward_kinematics.cpp kinematics/test_self_collision.cpp
          kinematics/test_configuration_sampling.cpp kinematics/test_four_finger_hand.cpp
          kinematics/test_collision_shapes.cpp kinematics/test_arm_kinematics.cpp
          kinematics/test_cell.cpp kinematics/test_joint_trajectory.cpp kinematics/test_mesh_formats.cpp
          kinematics/test_fcl_geometry.cpp
  LIBS tipgrasp::kinematics assimp::assimp)

tipgrasp_add_test(test_apps
  SOURCES apps/test_hand_commands.cpp apps/test_grasp_commands.cpp apps/test_plan_commands.cpp
          apps/test_evolve_commands.cpp apps/test_plots.cpp apps/test_perception_commands.cpp apps/test_cli.cpp apps/test_readme.cpp apps/test_evolve_config.cpp
          apps/test_execute_commands.cpp apps/test_hardware_commands.cpp apps/test_service.cpp
  LIBS tipgrasp::service tipgrasp::cli tipgrasp::perception opencv_imgcodecs opencv_core)
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
target_link_libraries(test_apps PRIVATE PkgConfig::HTTPLIB)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgcodecs)
target_include_directories(test_apps SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
add_dependencies(test_apps tipgrasp tipgrasp-cell tipgrasp-sdh-emulator tipgrasp-rsi-simulator service_client)
target_compile_definitions(test_apps PRIVATE TIPGRASP_CLI="$<TARGET_FILE:tipgrasp>"
  TIPGRASP_SDH_EMULATOR="$<TARGET_FILE:tipgrasp-sdh-emulator>"
  TIPGRASP_RSI_SIMULATOR="$<TARGET_FILE:tipgrasp-rsi-simulator>"
  TIPGRASP_SERVICE_CLIENT="$<TARGET_FILE:service_client>")

# Forward kinematics against a second implementation: Orocos KDL through kdl_parser (ROS-flavoured CMake config:
# kept in its own folder so its add_definitions do not leak; C++17 as ROS headers need).
if(TIPGRASP_TEST_KDL)
  add_subdirectory(kinematics/kdl)
endif()

tipgrasp_add_test(test_grasping
  SOURCES grasping/test_object_model.cpp grasping/test_grasp_quality.cpp grasping/test_hfts.cpp
          grasping/test_hand_pose_fit.cpp grasping/test_planner.cpp grasping/test_planner_search.cpp grasping/test_grasp_validation.cpp grasping/test_object_cloud.cpp
          grasping/test_polygon_q1.cpp grasping/test_plan_cost.cpp grasping/test_golden_plans.cpp
          grasping/test_arm_grasps.cpp grasping/test_pick_place_motion.cpp grasping/test_convex_hull.cpp
          grasping/test_approach_preshape.cpp
  LIBS tipgrasp::grasping tipgrasp::learning tipgrasp_test_support Threads::Threads)

tipgrasp_add_test(test_learning
  SOURCES learning/test_kdtree_heuristic.cpp learning/test_gaussian_mixture.cpp learning/test_regression_forest.cpp learning/test_forest_heuristic.cpp learning/test_memory.cpp learning/test_dreaming.cpp
          learning/test_many_grasps.cpp
  LIBS tipgrasp::learning TBB::tbb SQLite::SQLite3)
add_executable(memory_crash_child learning/memory_crash_child.cpp)
target_link_libraries(memory_crash_child PRIVATE tipgrasp::learning tipgrasp_warnings)
add_dependencies(test_learning memory_crash_child)
target_compile_definitions(test_learning PRIVATE TIPGRASP_MEMORY_CHILD="$<TARGET_FILE:memory_crash_child>")

tipgrasp_add_test(test_perception
  SOURCES perception/test_frame_io.cpp perception/test_simulated_kinect.cpp perception/test_segmentation.cpp
          perception/test_recognition.cpp perception/test_scene_map.cpp perception/test_shape_completion.cpp
          perception/test_real_frames.cpp perception/test_tracking.cpp
          perception/test_user_models.cpp
  LIBS tipgrasp::perception tipgrasp::learning tipgrasp::kinematics)
find_package(fcl REQUIRED)
target_link_libraries(test_perception PRIVATE fcl)
if(TIPGRASP_WITH_ROSBAG)
  add_subdirectory(perception/rosbag)
endif()

# The README's example runs and finds a grasp (exit 0) on the bundled data.
add_test(NAME Example.PlanGraspFindsAGraspOnTheBox COMMAND plan_grasp ${TIPGRASP_DATA_DIR})
set_tests_properties(Example.PlanGraspFindsAGraspOnTheBox PROPERTIES TIMEOUT 300 PASS_REGULAR_EXPRESSION "Q1 [0-9.e-]+, epsilon")

# No function in the libraries or apps is longer than 100 lines (scripts/function_lengths.py exits 1 and lists
# those that are).
add_test(NAME Codebase.NoFunctionOver100Lines COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/scripts/function_lengths.py --over 100)

# Simulated execution (MuJoCo) of planned motions; the planner fixture of tests/grasping.
find_package(mujoco 2.2 REQUIRED)
tipgrasp_add_test(test_robot_io
  SOURCES robot_io/test_mujoco_executor.cpp
  LIBS tipgrasp::robot_io tipgrasp::learning mujoco::mujoco)
target_include_directories(test_robot_io PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/grasping)

# The hardware drivers against their emulators over pseudo-terminals and loopback sockets the tests create.
tipgrasp_add_test(test_drivers
  SOURCES robot_io/test_sdh_protocol.cpp robot_io/test_sdh_hand.cpp robot_io/test_rsi.cpp
          robot_io/test_hardware_executor.cpp
  LIBS tipgrasp::robot_io Threads::Threads)
