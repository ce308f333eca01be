find_package(benchmark REQUIRED)
add_executable(bench_kinematics bench_kinematics.cpp)
target_link_libraries(bench_kinematics PRIVATE tipgrasp::kinematics benchmark::benchmark tipgrasp_warnings)
target_compile_definitions(bench_kinematics PRIVATE TIPGRASP_DATA_DIR="${TIPGRASP_DATA_DIR}")
