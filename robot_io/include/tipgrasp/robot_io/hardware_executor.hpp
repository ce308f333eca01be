#pragma once
/// Runs a pick-and-place motion on the real devices through their drivers (drivers.hpp): each arm segment
/// streamed at the controller's cycle while the hand is watched, each hand segment moved (all axes
/// arriving together) and waited for while the arm's loop is watched. Any fault of either device ends the
/// motion: the arm holds at its next cycle, the hand stops at once, and the result names the device, its
/// status and the segment. After the close the hand's state says whether the fingers met the object.
///
/// Frames: W the world, O the object, H the hand's root. Units: metres, radians, seconds.

#include <atomic>
#include <memory>
#include <mutex>

#include "tipgrasp/kinematics/cell.hpp"
#include "tipgrasp/kinematics/hand_model.hpp"
#include "tipgrasp/robot_io/executor.hpp"

namespace tipgrasp::robot_io {

struct HardwareOptions {
  /// A hand segment may take this much longer than planned before it is a stall, s (> 0). Default 1.0.
  double hand_margin_s = 1.0;
  /// An arm segment may end this long after its trajectory before it is a stall, s (> 0). Default 1.0.
  double arm_margin_s = 1.0;
  /// The hand is read this often while the arm moves, s (> 0). Default 0.01.
  double hand_watch_period_s = 0.01;
  /// Outside the close, a hand axis still positioning that has not moved for this long is stalled, s (> 0).
  /// Default 0.03 (with the 5 ms polls, a stall is reported within 40 ms; bench/results/2026-12-24-fault-stops).
  double hand_stall_s = 0.03;
  /// After the close, an axis this far short of its target (or blocked) met the object, rad (> 0).
  /// Default 0.5° (0.00873 rad).
  double grasp_detect_rad = 0.5 * M_PI / 180.0;
  /// Before the motion, the hand moves from where it is to the motion's first configuration at this
  /// share of its velocity limits, (0, 1]. Default 0.3.
  double hand_start_speed_scale = 0.3;
  /// The arm must be within this of the motion's first configuration, rad (> 0). Default 0.002.
  double arm_start_tolerance_rad = 0.002;
  /// After the release the arm goes back to the motion's start (home) the way it came, the arm's segments
  /// reversed (the same collision-checked paths, the object gone), so that the next motion can start;
  /// at this share of its velocity limits (and its square of the acceleration limits), (0, 1]. 0 leaves
  /// it over the bin. Default 0.5.
  double return_speed_scale = 0.5;
};

/// Throws InvalidArgument naming the first field outside its range.
void checkHardwareOptions(const HardwareOptions& options);
Json toJson(const HardwareOptions& options);

/// Drives `hand` and `arm` (connected, the hand powered); not thread-safe across calls (one motion at a
/// time: execute() serialises them). The drivers and `hand_model` must outlive the executor.
class HardwareExecutor : public Executor {
 public:
  HardwareExecutor(std::shared_ptr<const kinematics::Cell> cell, const kinematics::HandModel& hand_model,
                   HandDriver& hand, ArmDriver& arm, const HardwareOptions& options = {});
  std::string name() const override { return "hardware"; }
  ExecutionResult execute(const ExecutionRequest& request) const override;
  /// The emergency stop: the execution under way holds the arm at its next cycle and powers the hand's
  /// axes off, ending EmergencyStopped; later ones end so at once until clearEmergencyStop().
  /// Async-signal-safe (one atomic store): callable from a signal handler or another thread.
  void requestEmergencyStop() const { emergency_.store(true); }
  void clearEmergencyStop() const { emergency_.store(false); }

 private:
  struct Run;
  std::shared_ptr<const kinematics::Cell> cell_;
  const kinematics::HandModel* hand_model_;
  HandDriver* hand_;
  ArmDriver* arm_;
  HardwareOptions options_;
  mutable std::mutex mutex_;
  mutable std::atomic<bool> emergency_{false};
};

}  // namespace tipgrasp::robot_io
