#pragma once
/// The PC side of KUKA RSI (docs/hardware.md): a loop thread answers every `<Rob>` packet of the
/// controller with an `<AK>` correction relative to the pose at RSI's start and the packet's IPOC, to the
/// address it came from. Trajectories are streamed one sample per packet, timed by the controller's cycle
/// (sample k at k · cycle), not by the PC's clock. Every packet is validated, joint, velocity and
/// correction limits are enforced before a reply is sent, and a lost link stops the loop. Joint values in
/// the arm model's order (A1..A6), rad.

#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "tipgrasp/kinematics/arm_model.hpp"
#include "tipgrasp/robot_io/drivers.hpp"
#include "tipgrasp/robot_io/rsi_protocol.hpp"
#include "tipgrasp/robot_io/transport.hpp"

namespace tipgrasp::robot_io {

struct RsiArmOptions {
  /// The controller's cycle, s: 0.004 (KR C4 IPO_FAST) or 0.012 (IPO, KR C2). Default 0.004.
  double cycle_s = 0.004;
  /// No packet for this long after the first is a lost link, s (> cycle_s). Default 0.05.
  double link_timeout_s = 0.05;
  /// The correction limit relative to the start pose, deg (> 0): AXISCORR of a KR C4. Default 90.
  double correction_limit_deg = 90.0;
  /// A trajectory must start this close to where the arm is commanded, rad (> 0). Default 1e-3.
  double start_tolerance_rad = 1e-3;
  /// follow() ends once every joint is this close to the trajectory's end, rad (> 0). Default 1e-3.
  double arrival_tolerance_rad = 1e-3;
  /// Packets shorter than this before the first valid one are skipped (older RSI sends an empty <Rob>
  /// first), bytes (≥ 0). Default 100.
  int first_packet_min_bytes = 100;
  /// Ask for SCHED_FIFO priority for the loop thread (needs CAP_SYS_NICE; refused silently otherwise).
  bool realtime_priority = true;
};

/// Throws InvalidArgument naming the first field outside its range.
void checkRsiArmOptions(const RsiArmOptions& options);

class RsiArm : public ArmDriver {
 public:
  /// Takes the bound socket; `arm` (6 joints) must outlive the driver. Throws InvalidArgument for another
  /// number of joints or bad options.
  RsiArm(std::unique_ptr<UdpSocket> socket, const kinematics::ArmModel& arm, RsiArmOptions options = {});
  ~RsiArm() override;  ///< stops the loop

  std::string describe() const override;
  int numJoints() const override { return rsi::kNumAxes; }
  double cycleTime() const override { return options_.cycle_s; }
  DriverResult connect(double timeout_s) override;
  DriverResult follow(const kinematics::JointTrajectory& trajectory, double timeout_s) override;
  std::optional<std::string> refuses(const kinematics::JointTrajectory& trajectory) const override;
  DriverResult readState(ArmState& state) override;
  DriverResult stop() override;
  DriverResult health() override;

  FollowTrace lastTrace() const override;
  /// Each reply's latency, from the packet's arrival to the reply's send, s (since connect()).
  std::vector<double> replyLatencies() const;
  /// Ends the loop: the controller gets no more replies (its late counter stops RSI).
  void disconnect();
  /// Packets skipped because a newer one was already queued behind them.
  std::uint64_t stalePackets() const { return stale_; }
  /// The loop thread got SCHED_FIFO (RsiArmOptions::realtime_priority).
  bool realtimeGranted() const { return realtime_; }

 private:
  void loop();
  bool receivePacket(char* buf, std::size_t capacity, rsi::RobotState& state, bool& skip);
  Eigen::VectorXd nextCommand(const rsi::RobotState& state);
  void fault(DriverStatus status, const std::string& message);
  /// The limits check against the start pose `start` (rad); with `command` (rad), also that it starts
  /// there. Called without mutex_: sampling a long trajectory must not delay the loop's replies.
  std::optional<std::string> checkTrajectory(const kinematics::JointTrajectory& trajectory,
                                             const Eigen::VectorXd& start,
                                             const std::optional<Eigen::VectorXd>& command) const;

  std::unique_ptr<UdpSocket> socket_;
  const kinematics::ArmModel* arm_;
  RsiArmOptions options_;
  std::thread thread_;
  std::atomic<bool> quit_{false}, hold_{false}, realtime_{false};
  std::atomic<std::uint64_t> stale_{0};

  mutable std::mutex mutex_;
  std::condition_variable changed_;
  bool connected_ = false, running_ = false;
  DriverResult fault_;
  Eigen::VectorXd start_rad_, q_command_, q_actual_;
  std::uint64_t ipoc_ = 0, cycles_ = 0, late_ = 0;
  std::optional<kinematics::JointTrajectory> trajectory_;
  long sample_ = 0;  ///< the next trajectory sample's index
  /// cycles_ when the reply with the trajectory's last sample was built (-1: not yet); follow() ends on
  /// a later packet's actual angles.
  long end_sent_at_ = -1;
  std::optional<Eigen::VectorXd> last_sample_;  ///< the sample the last reply sent (for the trace)
  FollowTrace trace_;
  std::vector<double> latencies_;
};

}  // namespace tipgrasp::robot_io
