#pragma once
/// The hardware driver interfaces: a hand driver (SdhHand over the SDH's serial/TCP protocol) and an arm
/// driver (RsiArm, the PC side of KUKA RSI), as the hardware executor (hardware_executor.hpp) uses them.
/// Joint values in the models' order and units: the hand's actuated coordinates q (rad), the arm's joints
/// (rad). Every call that waits has a timeout; every call returns a DriverResult and never throws for a
/// device's or a link's failure.

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "tipgrasp/kinematics/joint_trajectory.hpp"

namespace tipgrasp::robot_io {

/// How a driver call ended.
enum class DriverStatus {
  Ok,
  LinkLost,          ///< no reply within the timeout, or the peer closed the link
  ProtocolError,     ///< replies that do not parse, or answer another command, after every retry
  DeviceError,       ///< the device reported an error (an `E<n>`, RSI stopped by the controller)
  OverTemperature,   ///< a motor above its temperature limit (the hand)
  Stalled,           ///< an axis that should move did not arrive within the timeout
  LimitViolation,    ///< a target or a speed beyond the joint or velocity limits: refused, nothing sent
  EmergencyStopped,  ///< a stop or the emergency stop ended the call
  NotConnected,      ///< the driver has no live link (never connected, or stopped after a fault)
};
/// "ok", "link_lost", "protocol_error", "device_error", "over_temperature", "stalled", "limit_violation",
/// "emergency_stopped", "not_connected".
const char* toString(DriverStatus status);

struct DriverResult {
  DriverStatus status = DriverStatus::Ok;
  /// What happened, naming the device and the reason ("hand tcp://10.0.0.5:23: no reply to 'state' within
  /// 0.04 s"); empty when Ok.
  std::string message;
  bool ok() const { return status == DriverStatus::Ok; }
  static DriverResult success() { return {}; }
};

/// The hand as its driver reads it.
struct HandState {
  Eigen::VectorXd q;             ///< actual joint values, rad
  Eigen::VectorXd qd;            ///< actual joint speeds, rad/s
  std::vector<bool> moving;      ///< per axis: still positioning
  std::vector<bool> blocked;     ///< per axis: stopped against something before its target
  Eigen::VectorXd temperatures;  ///< motor temperatures, °C (empty if not read)
};

/// A hand's driver. Not thread-safe: one caller at a time.
class HandDriver {
 public:
  virtual ~HandDriver() = default;
  /// "sdh tcp://10.0.0.5:23": for messages.
  virtual std::string describe() const = 0;
  virtual int numAxes() const = 0;
  /// Starts a move of every axis to `q_target` (rad) with each axis's speed at most `speed` (rad/s, ≥ 0).
  /// LimitViolation, and nothing moves, if a target is outside the joint limits or a speed above the
  /// velocity limits. Returns once the move has started.
  virtual DriverResult move(const Eigen::VectorXd& q_target, const Eigen::VectorXd& speed) = 0;
  /// Waits until no axis moves, at most `timeout_s`; Stalled names the axes still moving then (their
  /// targets stay: a hand closed on an object keeps pushing; the caller decides to stop). Between polls it
  /// asks `keep_going` (if given) and returns EmergencyStopped at once when it says no. With
  /// `stall_after_s` > 0, an axis still positioning that has not moved for that long is Stalled at once
  /// (something in its way; not for a close, whose axes rest on the object).
  virtual DriverResult waitForMotion(double timeout_s, const std::function<bool()>& keep_going = {},
                                     double stall_after_s = 0.0) = 0;
  virtual DriverResult readState(HandState& state, bool with_temperatures) = 0;
  /// One cheap check that the hand still answers and every axis is powered (while it holds a grasp):
  /// DeviceError or OverTemperature naming the axes that lost power.
  virtual DriverResult checkHealth() = 0;
  /// Stops every axis where it is.
  virtual DriverResult stop() = 0;
  /// Powers every axis off, then sets the targets to the actual angles (a later power-on does not jump).
  virtual DriverResult emergencyStop() = 0;
  virtual DriverResult setPower(bool on) = 0;
};

/// The arm as its driver reads it.
struct ArmState {
  Eigen::VectorXd q;          ///< actual joint values, rad
  Eigen::VectorXd q_command;  ///< the setpoint last sent, rad
  std::uint64_t ipoc = 0;     ///< the controller's last time stamp
  std::uint64_t cycles = 0;   ///< packets answered since connect()
  std::uint64_t late = 0;     ///< packets answered after the cycle (or not at all)
  bool running = false;       ///< the interface is answering the controller
};

/// What one ArmDriver::follow() saw: the controller's actual angles against the trajectory.
struct FollowTrace {
  int cycles = 0;
  /// The largest |actual − trajectory(t)| over the joints and the cycles, rad; the actual angle of the
  /// packet after a reply is compared with the sample that reply sent.
  double max_tracking_error = 0.0;
};

/// An arm's driver that streams joint positions at the controller's cycle. Implementations keep their
/// own real-time loop; the calls below may come from another thread than that loop.
class ArmDriver {
 public:
  virtual ~ArmDriver() = default;
  /// "kuka-rsi udp://0.0.0.0:49152": for messages.
  virtual std::string describe() const = 0;
  virtual int numJoints() const = 0;
  /// The controller's cycle, s.
  virtual double cycleTime() const = 0;
  /// Waits for the controller's first packet, at most `timeout_s`, and holds its pose from then on.
  virtual DriverResult connect(double timeout_s) = 0;
  /// Streams `trajectory` (rad, starting where the arm is) one sample per controller cycle and waits for
  /// its end, at most duration + `timeout_s`. LimitViolation, and nothing moves, if a sample is beyond the
  /// joint limits, a speed beyond the velocity limits, or the trajectory starts away from the arm.
  virtual DriverResult follow(const kinematics::JointTrajectory& trajectory, double timeout_s) = 0;
  /// Why follow() would refuse `trajectory` wherever it starts (joint, velocity or correction limits), or
  /// null: for checking a whole motion before any of it moves.
  virtual std::optional<std::string> refuses(const kinematics::JointTrajectory& trajectory) const = 0;
  virtual DriverResult readState(ArmState& state) = 0;
  /// Holds the arm where it is commanded now (the setpoint stops changing at the next cycle); a follow()
  /// under way returns EmergencyStopped. Callable from any thread.
  virtual DriverResult stop() = 0;
  /// The first fault the loop saw since connect() (Ok if none): a lost link, a malformed packet.
  virtual DriverResult health() = 0;
  /// The last follow()'s trace.
  virtual FollowTrace lastTrace() const = 0;
};

}  // namespace tipgrasp::robot_io
