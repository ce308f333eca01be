# tipgrasp::robot_io — the executor interface, simulated execution in MuJoCo, the hardware drivers (the
# Schunk SDH over serial/TCP, KUKA RSI over UDP) and their emulators. Depends on core, kinematics, grasping
# (docs/design.md).
find_package(mujoco 2.2 REQUIRED)
find_package(Threads REQUIRED)
find_package(tinyxml2 REQUIRED)  # RSI's XML packets (Debian's libtinyxml2-dev, also urdfdom's parser)
add_library(tipgrasp_robot_io
  src/drivers.cpp
  src/executor.cpp
  src/hardware_executor.cpp
  src/mjcf_scene.cpp
  src/mujoco_executor.cpp
  src/rsi_arm.cpp
  src/rsi_protocol.cpp
  src/rsi_simulator.cpp
  src/sdh_emulator.cpp
  src/sdh_emulator_server.cpp
  src/sdh_hand.cpp
  src/sdh_protocol.cpp
  src/transport.cpp)
add_library(tipgrasp::robot_io ALIAS tipgrasp_robot_io)
target_include_directories(tipgrasp_robot_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tipgrasp_robot_io PUBLIC tipgrasp::core tipgrasp::kinematics tipgrasp::grasping Threads::Threads
                      PRIVATE mujoco::mujoco tinyxml2::tinyxml2 tipgrasp_warnings)
# GCC 12 at -O3 warns -Wrestrict inside std::string's operator+(const char*, string&&), a false positive
# (GCC bug 105329) that the drivers' message building trips; off for this library only.
target_compile_options(tipgrasp_robot_io PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)

# The emulators as their own executables (docs/hardware.md).
add_executable(tipgrasp-sdh-emulator tools/sdh_emulator_main.cpp)
target_link_libraries(tipgrasp-sdh-emulator PRIVATE tipgrasp::robot_io tipgrasp_warnings)
add_executable(tipgrasp-rsi-simulator tools/rsi_simulator_main.cpp)
target_link_libraries(tipgrasp-rsi-simulator PRIVATE tipgrasp::robot_io tipgrasp_warnings)
target_compile_definitions(tipgrasp-rsi-simulator PRIVATE TIPGRASP_DATA_DIR="${TIPGRASP_DATA_DIR}")

tipgrasp_precompile(tipgrasp_robot_io)
