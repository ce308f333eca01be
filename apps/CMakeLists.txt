find_package(CLI11 REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)

add_library(tipgrasp_cli src/hand_commands.cpp src/grasp_commands.cpp src/plan_commands.cpp src/plots.cpp
  src/evolve_commands.cpp src/evolve_support.cpp src/rstar_table.cpp src/evolution_report.cpp src/perception_commands.cpp
  src/execute_commands.cpp src/hardware_commands.cpp
  src/run_in_cell.cpp)
add_library(tipgrasp::cli ALIAS tipgrasp_cli)
target_include_directories(tipgrasp_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tipgrasp_cli PUBLIC tipgrasp::robot_io tipgrasp::perception tipgrasp::learning tipgrasp::grasping tipgrasp::kinematics tipgrasp::core PRIVATE opencv_core opencv_imgproc opencv_imgcodecs tipgrasp_warnings)
target_compile_definitions(tipgrasp_cli PRIVATE TIPGRASP_DATA_DIR="${TIPGRASP_DATA_DIR}")

# The command line: main.cpp registers one command per file of src/commands/.
add_executable(tipgrasp src/main.cpp
  src/commands/fk.cpp src/commands/hand.cpp src/commands/quality.cpp src/commands/plan.cpp src/commands/demo.cpp
  src/commands/evolve.cpp src/commands/compare_evolutions.cpp src/commands/simulate_scene.cpp
  src/commands/perceive.cpp src/commands/run.cpp src/commands/execute.cpp src/commands/hardware.cpp
  src/commands/write_json.cpp)
target_link_libraries(tipgrasp PRIVATE tipgrasp_cli CLI11::CLI11 tipgrasp_warnings)
