find_package(benchmark REQUIRED)
add_executable(bench_kinematics bench_kinematics.cpp)
find_package(assimp REQUIRED)
target_link_libraries(bench_kinematics PRIVATE tipgrasp::kinematics assimp::assimp benchmark::benchmark tipgrasp_warnings)
target_compile_definitions(bench_kinematics PRIVATE TIPGRASP_DATA_DIR="${TIPGRASP_DATA_DIR}")

add_executable(bench_planner bench_planner.cpp)
target_link_libraries(bench_planner PRIVATE tipgrasp::cli tipgrasp::learning tipgrasp::grasping tipgrasp_test_support
                      benchmark::benchmark tipgrasp_warnings)
target_compile_definitions(bench_planner PRIVATE TIPGRASP_DATA_DIR="${TIPGRASP_DATA_DIR}")

add_executable(bench_learning bench_learning.cpp)
target_link_libraries(bench_learning PRIVATE tipgrasp::learning benchmark::benchmark tipgrasp_warnings)
target_compile_definitions(bench_learning PRIVATE TIPGRASP_DATA_DIR="${TIPGRASP_DATA_DIR}")

add_executable(bench_perception bench_perception.cpp)
target_link_libraries(bench_perception PRIVATE tipgrasp::perception benchmark::benchmark tipgrasp_warnings)
target_compile_definitions(bench_perception PRIVATE TIPGRASP_DATA_DIR="${TIPGRASP_DATA_DIR}")

add_executable(heuristic_error heuristic_error.cpp)
target_link_libraries(heuristic_error PRIVATE tipgrasp::learning tipgrasp::grasping tipgrasp_warnings)
target_compile_definitions(heuristic_error PRIVATE TIPGRASP_DATA_DIR="${TIPGRASP_DATA_DIR}")

add_executable(rstar_codes rstar_codes.cpp)
target_link_libraries(rstar_codes PRIVATE tipgrasp::cli tipgrasp::learning tipgrasp::grasping tipgrasp_warnings)
target_compile_definitions(rstar_codes PRIVATE TIPGRASP_DATA_DIR="${TIPGRASP_DATA_DIR}")

add_executable(bench_arm bench_arm.cpp)
target_link_libraries(bench_arm PRIVATE tipgrasp::cli tipgrasp::learning tipgrasp::grasping tipgrasp::robot_io tipgrasp_warnings)
target_compile_definitions(bench_arm PRIVATE TIPGRASP_DATA_DIR="${TIPGRASP_DATA_DIR}")

add_executable(bench_fig11 bench_fig11.cpp)
target_link_libraries(bench_fig11 PRIVATE tipgrasp::cli tipgrasp::learning tipgrasp::grasping tipgrasp::robot_io tipgrasp_warnings)

add_executable(toblerone_rests toblerone_rests.cpp)
target_link_libraries(toblerone_rests PRIVATE tipgrasp::cli tipgrasp::learning tipgrasp::grasping tipgrasp::robot_io tipgrasp_warnings)

add_executable(unknown_objects unknown_objects.cpp)
target_link_libraries(unknown_objects PRIVATE tipgrasp::cli tipgrasp::learning tipgrasp::perception tipgrasp_warnings)

add_executable(unknown_picks unknown_picks.cpp)
target_link_libraries(unknown_picks PRIVATE tipgrasp::cli tipgrasp::learning tipgrasp::perception tipgrasp::robot_io tipgrasp_warnings)

add_executable(tracking tracking.cpp)
target_link_libraries(tracking PRIVATE tipgrasp::cli tipgrasp::perception tipgrasp_warnings)

add_executable(rsi_latency rsi_latency.cpp)
target_link_libraries(rsi_latency PRIVATE tipgrasp::cli tipgrasp::robot_io tipgrasp_warnings)
target_compile_definitions(rsi_latency PRIVATE TIPGRASP_DATA_DIR="${TIPGRASP_DATA_DIR}")

add_executable(fault_stops fault_stops.cpp)
target_link_libraries(fault_stops PRIVATE tipgrasp::robot_io tipgrasp_warnings)
target_compile_definitions(fault_stops PRIVATE TIPGRASP_DATA_DIR="${TIPGRASP_DATA_DIR}")
