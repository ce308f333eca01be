#pragma once
// One execution of a motion by the hardware executor on freshly started emulated devices (the SDH on a
// pseudo-terminal, the controller on 127.0.0.1), with what each device saw: for the executor's tests and
// the fault-stop bench.
#include <chrono>
#include <memory>
#include <thread>

#include "emulated_devices.hpp"
#include "tipgrasp/kinematics/cell.hpp"
#include "tipgrasp/robot_io/hardware_executor.hpp"
#include "tipgrasp/robot_io/rsi_arm.hpp"
#include "tipgrasp/robot_io/sdh_hand.hpp"

namespace tipgrasp::robot_io::test {

struct Outcome {
  ExecutionResult result;
  double wall_s = 0.0;
  std::vector<RsiCycle> cycles;  ///< the controller's record
  SdhEmulator hand;              ///< the emulated hand at the end
  std::string controller_why;
  double offset_s = 0.0;  ///< from the controller's start to the execution's
  /// When the hand's and the controller's emulation began, and the execution, on the steady clock.
  std::chrono::steady_clock::time_point hand_start, controller_start, execution_start;
  std::string setup_error;  ///< why connecting a device failed ("" if none did)
};

/// One execution on freshly started emulated devices; with `emergency_after_s` ≥ 0, the emergency stop is
/// requested that long after the execution began; `hand_driver` configures the SDH's driver (its defaults).
inline Outcome runOnEmulators(const kinematics::Cell& cell_model, const kinematics::HandModel& hand_model,
                              const grasping::PickPlaceMotion& motion, const SdhEmulatorOptions& hand_options,
                              const RsiSimulatorOptions& arm_options, double emergency_after_s = -1.0,
                              const SdhHandOptions& hand_driver = {}) {
  const auto cell = std::make_shared<const kinematics::Cell>(cell_model);
  auto pc = std::make_unique<UdpSocket>("127.0.0.1", 0);
  RsiSimulatorOptions so = arm_options;
  for (int k = 0; k < 6; ++k) so.max_speed[k] = cell->arm->velocityLimits()[k] * 180.0 / M_PI;
  EmulatedController controller(pc->port(), so);
  EmulatedHand emulated(false, hand_options);
  RsiArm arm(std::move(pc), *cell->arm);
  SdhHand hand(openStream(parsePortSpec(emulated.port(), "test"), 1.0), hand_model, hand_driver);
  std::string setup;
  for (const auto& r : {hand.connect(), hand.setPower(true), arm.connect(2.0)})
    if (!r.ok()) setup += r.message + "; ";
  HardwareExecutor executor(cell, hand_model, hand, arm);
  ExecutionRequest request;
  request.motion = &motion;
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  Outcome out;
  std::thread operator_thread;  // presses the emergency stop after emergency_after_s
  if (emergency_after_s >= 0.0)
    operator_thread = std::thread([&] {
      std::this_thread::sleep_for(std::chrono::duration<double>(emergency_after_s));
      executor.requestEmergencyStop();
    });
  out.result = executor.execute(request);
  if (operator_thread.joinable()) operator_thread.join();
  out.offset_s = std::chrono::duration<double>(t0 - controller.started()).count();
  out.wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  out.hand_start = emulated.started();
  out.controller_start = controller.started();
  out.execution_start = t0;
  out.setup_error = setup;
  std::this_thread::sleep_for(std::chrono::milliseconds(80));  // cycles after the end: the arm holds
  arm.disconnect();
  out.controller_why = controller.why();
  out.cycles = controller.finish().cycles();
  out.hand = emulated.finish();
  return out;
}

}  // namespace tipgrasp::robot_io::test
