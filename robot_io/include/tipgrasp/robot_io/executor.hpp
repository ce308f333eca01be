#pragma once
/// The executor interface: runs a pick-and-place motion (grasping/pick_place_motion.hpp) on a robot,
/// simulated or real, and says how it went. Frames: W the world, O the object, H the hand's root. Units:
/// metres, radians, seconds.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "tipgrasp/core/json.hpp"
#include "tipgrasp/core/types.hpp"
#include "tipgrasp/grasping/object_model.hpp"
#include "tipgrasp/grasping/pick_place_motion.hpp"
#include "tipgrasp/robot_io/drivers.hpp"

namespace tipgrasp::robot_io {

enum class ExecutionOutcome {
  Succeeded,            ///< the object ended in the bin
  Unreachable,          ///< no motion (the motion's status says why); nothing was run
  TippedBeforeContact,  ///< the object moved before the fingers had closed on it
  Slipped,              ///< the object left the hand during the lift or the carry
  NotInBin,             ///< released, but not inside the bin when it came to rest
  /// On hardware: the motion ran to its end and the fingers closed on something (the bin is not
  /// observed). Counts as succeeded().
  Completed,
  /// On hardware: the fingers closed to their targets without meeting the object; the motion stopped
  /// after the close.
  NothingGrasped,
  /// On hardware: a device failed or its link was lost (ExecutionResult::hardware says which and how);
  /// both devices were stopped.
  DeviceFault,
  /// On hardware: the emergency stop was requested (HardwareExecutor::requestEmergencyStop, Ctrl-C in the
  /// commands): the arm held, the hand's axes powered off.
  EmergencyStopped,
};
/// "succeeded", "unreachable", "tipped_before_contact", "slipped", "not_in_bin", "completed",
/// "nothing_grasped", "device_fault", "emergency_stopped".
const char* toString(ExecutionOutcome outcome);

/// One object of the scene the executor runs in, resting at X_WO.
struct SceneObject {
  const grasping::ObjectModel* object = nullptr;
  Pose X_WO = Pose::Identity();
};

struct ExecutionRequest {
  /// The object to pick and its pose; it must outlive the call.
  SceneObject target;
  /// Other objects on the table (may be empty).
  std::vector<SceneObject> others;
  /// A planned motion (motion.planned()); an unplanned one gives Unreachable.
  const grasping::PickPlaceMotion* motion = nullptr;
};

/// The robot and the objects at one instant of an execution.
struct ExecutionSnapshot {
  /// "start", a segment's name at its end ("preshape", ..., "release"), "stopped" where a failure cut the
  /// run short, or "end" once the objects came to rest.
  std::string name;
  double t = 0.0;  ///< s since the start
  Eigen::VectorXd q_arm, q_hand;
  /// The objects' poses in W: the target first, then the others in the request's order.
  std::vector<Pose> X_WO;
};

/// What a hardware execution saw of its devices.
struct HardwareReport {
  /// The failed device, "hand" or "arm", and its driver's status; "" and Ok when none failed.
  std::string device;
  DriverStatus status = DriverStatus::Ok;
  /// The segment during which it failed ("" before the first, "connect").
  std::string segment;
  /// After the close: an axis stopped against something (blocked, or short of its target).
  bool grasp_detected = false;
  /// The largest |actual − commanded| arm angle over the arm's segments, rad, and the cycles streamed.
  double max_tracking_error = 0.0;
  long arm_cycles = 0;
  /// When the fault was detected, s since the execution's start (0 without a fault), and from then until
  /// both devices were told to stop, s.
  double fault_s = 0.0;
  double stop_s = 0.0;
};

struct ExecutionResult {
  ExecutionOutcome outcome = ExecutionOutcome::Unreachable;
  bool succeeded() const {
    return outcome == ExecutionOutcome::Succeeded || outcome == ExecutionOutcome::Completed;
  }
  std::string reason;
  /// Largest displacement of the object's centre of mass in the hand frame during the lift and during the
  /// carry to the bin, from where it was when the fingers had closed, m.
  double lift_slip = 0.0, carry_slip = 0.0;
  /// Largest displacement of the object from its resting pose before the fingers began to close, m.
  double push_before_contact = 0.0;
  /// The object's centre of mass inside the bin's inner volume at the end.
  bool in_bin = false;
  /// The object's final pose.
  Pose X_WO_final = Pose::Identity();
  /// Simulated (or executed) time and the wall-clock time it took, s.
  double executed_s = 0.0, wall_s = 0.0;
  /// The key instants: the start, each segment's end and the end (for scene files of what happened).
  std::vector<ExecutionSnapshot> snapshots;
  /// Set by the hardware executor.
  std::optional<HardwareReport> hardware;
};

Json toJson(const ExecutionResult& result);

/// Runs motions. Implementations: MujocoExecutor (simulated), HardwareExecutor (the drivers).
class Executor {
 public:
  virtual ~Executor() = default;
  /// "sim" for the simulator; a driver's name for hardware.
  virtual std::string name() const = 0;
  virtual ExecutionResult execute(const ExecutionRequest& request) const = 0;
};

}  // namespace tipgrasp::robot_io
