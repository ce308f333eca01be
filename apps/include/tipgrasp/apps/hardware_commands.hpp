#pragma once
/// The real cell's devices as the commands use them: `--executor hardware --hand-port ... --arm-port ...`
/// (the SDH over serial or TCP, the KR5 over RSI), `hand-check` and `arm-check` for bring-up
/// (docs/hardware.md). Units: radians, seconds (degrees where the JSON says so).

#include <memory>
#include <string>

#include "tipgrasp/core/json.hpp"
#include "tipgrasp/kinematics/cell.hpp"
#include "tipgrasp/kinematics/hand_model.hpp"
#include "tipgrasp/robot_io/hardware_executor.hpp"
#include "tipgrasp/robot_io/rsi_arm.hpp"
#include "tipgrasp/robot_io/sdh_hand.hpp"

namespace tipgrasp::apps {

/// Where the devices are and how to talk to them.
struct HardwarePorts {
  /// "tcp://HOST[:PORT]" or "serial:/dev/...": the hand; no default (the user names it).
  std::string hand_port;
  /// "udp://ADDRESS:PORT" the PC listens on for the controller's RSI packets (the RSI config's target).
  std::string arm_port;
  /// The hand driver's options (ASCII by default) and the RSI loop's (4 ms cycle by default).
  robot_io::SdhHandOptions hand;
  robot_io::RsiArmOptions arm;
  /// How long to wait for the hand's TCP connection and for the controller's first packet, s (> 0).
  /// Default 5.
  double connect_timeout_s = 5.0;
};

/// The connected devices. Construction connects (the hand powered, the arm's loop answering the
/// controller); a device that cannot be reached throws robot_io::LinkError naming it and why.
class HardwareDevices {
 public:
  /// Either port may be empty when only the other device is wanted (hand-check, arm-check).
  HardwareDevices(const HardwarePorts& ports, const kinematics::HandModel* hand,
                  const kinematics::ArmModel* arm);
  robot_io::SdhHand& hand() const;
  robot_io::RsiArm& arm() const;

 private:
  std::unique_ptr<robot_io::SdhHand> hand_;
  std::unique_ptr<robot_io::RsiArm> arm_;
};

/// `hand-check`: the firmware, the axes' angles, states and temperatures, then `axis` moved by `degrees`
/// and back at a tenth of its speed limit. JSON {port, firmware, q_deg, temperatures_c, axis, moved_deg,
/// move_s, returned, status, reason}; "status" "ok" or a DriverStatus.
Json handCheck(const HardwarePorts& ports, const kinematics::HandModel& hand, int axis, double degrees);

/// `arm-check`: the controller's first packet awaited, its angles, then `joint` (0..5) moved by `degrees`
/// and back at a tenth of its limits, with the loop's reply latencies. JSON {port, cycle_s, q_deg, joint,
/// moved_deg, max_tracking_error_deg, latency_ms {p50, p99, max}, late, status, reason}.
Json armCheck(const HardwarePorts& ports, const kinematics::ArmModel& arm, int joint, double degrees);

/// p50, p99 and max of `samples` (s) in ms.
Json latencySummary(std::vector<double> samples);

}  // namespace tipgrasp::apps
