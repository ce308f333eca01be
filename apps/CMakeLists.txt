find_package(CLI11 REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)

# The planning commands' library: what `tipgrasp` links (no perception, no executors: its start-up,
# bench/results/2026-12-24-cli-startup).
add_library(tipgrasp_cli_planning src/hand_commands.cpp src/grasp_commands.cpp src/plan_commands.cpp)
add_library(tipgrasp::cli_planning ALIAS tipgrasp_cli_planning)
target_include_directories(tipgrasp_cli_planning PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tipgrasp_cli_planning PUBLIC tipgrasp::learning tipgrasp::grasping tipgrasp::kinematics tipgrasp::core PRIVATE tipgrasp_warnings)
target_compile_definitions(tipgrasp_cli_planning PRIVATE TIPGRASP_DATA_DIR="${TIPGRASP_DATA_DIR}")

# Everything else the commands do: perception, execution, hardware, the evolution loop.
add_library(tipgrasp_cli src/plots.cpp
  src/evolve_commands.cpp src/evolve_support.cpp src/rstar_table.cpp src/evolution_report.cpp src/perception_commands.cpp
  src/execute_commands.cpp src/hardware_commands.cpp
  src/run_in_cell.cpp)
add_library(tipgrasp::cli ALIAS tipgrasp_cli)
target_include_directories(tipgrasp_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tipgrasp_cli PUBLIC tipgrasp::cli_planning tipgrasp::robot_io tipgrasp::perception tipgrasp::learning tipgrasp::grasping tipgrasp::kinematics tipgrasp::core PRIVATE opencv_core opencv_imgproc opencv_imgcodecs tipgrasp_warnings)
target_compile_definitions(tipgrasp_cli PRIVATE TIPGRASP_DATA_DIR="${TIPGRASP_DATA_DIR}")

# The grasp service (docs/service.md): requests parsed and answered (transport-free), and on HTTP through
# cpp-httplib (Debian's libcpp-httplib-dev; why: docs/design.md "Dependencies").
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
add_library(tipgrasp_service_requests src/service_requests.cpp)
target_include_directories(tipgrasp_service_requests PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tipgrasp_service_requests PUBLIC tipgrasp::core PRIVATE tipgrasp_warnings)
add_library(tipgrasp_service src/service/grasp_service.cpp src/service/http_service.cpp)
add_library(tipgrasp::service ALIAS tipgrasp_service)
target_link_libraries(tipgrasp_service PUBLIC tipgrasp_service_requests tipgrasp_cli PRIVATE PkgConfig::HTTPLIB tipgrasp_warnings)

# The command line (docs/design.md "Executables"): one file per command in src/commands/. `tipgrasp` runs the
# planning commands and hands the others to `tipgrasp-cell`, which runs them all.
add_library(tipgrasp_planning_commands OBJECT src/commands/fk.cpp src/commands/hand.cpp src/commands/quality.cpp
  src/commands/plan.cpp src/commands/write_json.cpp src/commands/dispatch.cpp)
target_link_libraries(tipgrasp_planning_commands PUBLIC tipgrasp_cli_planning CLI11::CLI11 PRIVATE tipgrasp_warnings)
add_executable(tipgrasp src/main.cpp)
target_link_libraries(tipgrasp PRIVATE tipgrasp_planning_commands tipgrasp_warnings)
add_dependencies(tipgrasp tipgrasp-cell)
add_executable(tipgrasp-cell src/main_cell.cpp src/commands/plan_execute.cpp
  src/commands/demo.cpp
  src/commands/evolve.cpp src/commands/compare_evolutions.cpp src/commands/simulate_scene.cpp
  src/commands/perceive.cpp src/commands/run.cpp src/commands/execute.cpp src/commands/hardware.cpp
  src/commands/serve.cpp)
target_link_libraries(tipgrasp-cell PRIVATE tipgrasp_planning_commands tipgrasp_service tipgrasp_warnings)
tipgrasp_fuzzed_sources(src/service_requests.cpp src/grasp_commands.cpp)
tipgrasp_precompile(tipgrasp_cli_planning)
tipgrasp_precompile(tipgrasp_cli)
tipgrasp_precompile(tipgrasp_planning_commands <CLI/CLI.hpp>)
tipgrasp_precompile(tipgrasp-cell <CLI/CLI.hpp>)
