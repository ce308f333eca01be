#include "tipgrasp/robot_io/rsi_arm.hpp"

#include <chrono>
#include <cmath>

#include "detail/realtime.hpp"
#include "tipgrasp/core/error.hpp"

namespace tipgrasp::robot_io {
namespace {

using Clock = std::chrono::steady_clock;
constexpr double kDegPerRad = 180.0 / M_PI;

Eigen::VectorXd toRadians(const rsi::AxisDegrees& d) {
  Eigen::VectorXd q(rsi::kNumAxes);
  for (int k = 0; k < rsi::kNumAxes; ++k) q[k] = d[k] / kDegPerRad;
  return q;
}

std::string degrees(double rad) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", rad * kDegPerRad);
  return buf;
}

}  // namespace

void checkRsiArmOptions(const RsiArmOptions& o) {
  requireOption(o.cycle_s > 0.0, "RsiArmOptions.cycle_s", "> 0 s", o.cycle_s);
  requireOption(o.link_timeout_s > o.cycle_s, "RsiArmOptions.link_timeout_s", "> cycle_s", o.link_timeout_s);
  requireOption(o.correction_limit_deg > 0.0, "RsiArmOptions.correction_limit_deg", "> 0 deg",
                o.correction_limit_deg);
  requireOption(o.start_tolerance_rad > 0.0, "RsiArmOptions.start_tolerance_rad", "> 0 rad",
                o.start_tolerance_rad);
  requireOption(o.arrival_tolerance_rad > 0.0, "RsiArmOptions.arrival_tolerance_rad", "> 0 rad",
                o.arrival_tolerance_rad);
  requireOption(o.first_packet_min_bytes >= 0, "RsiArmOptions.first_packet_min_bytes", ">= 0",
                o.first_packet_min_bytes);
}

RsiArm::RsiArm(std::unique_ptr<UdpSocket> socket, const kinematics::ArmModel& arm, RsiArmOptions options)
    : socket_(std::move(socket)), arm_(&arm), options_(options) {
  checkRsiArmOptions(options_);
  if (!socket_) throw InvalidArgument(describeMismatch("RsiArm", "a bound UDP socket", "none"));
  if (arm.numJoints() != rsi::kNumAxes)
    throw InvalidArgument(
        describeMismatch("RsiArm", "an arm of 6 joints (A1..A6)", std::to_string(arm.numJoints())));
}

RsiArm::~RsiArm() {
  disconnect();
}

void RsiArm::disconnect() {
  quit_ = true;
  if (thread_.joinable()) thread_.join();
}

std::string RsiArm::describe() const {
  return "arm kuka-rsi " + socket_->address();
}

void RsiArm::fault(DriverStatus status, const std::string& message) {
  // mutex_ held by the caller
  if (fault_.ok()) fault_ = {status, describe() + ": " + message};
  hold_ = true;
  changed_.notify_all();  // a follow() under way returns at once
}

DriverResult RsiArm::connect(double timeout_s) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (connected_) return DriverResult::success();
  }
  if (!thread_.joinable()) {
    latencies_.reserve(1u << 16);
    thread_ = std::thread([this] { loop(); });
  }
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait_for(lock, std::chrono::duration<double>(timeout_s),
                    [&] { return connected_ || !fault_.ok(); });
  if (!fault_.ok()) return fault_;
  if (connected_) return DriverResult::success();
  return {DriverStatus::NotConnected, describe() + ": no packet from the controller within " +
                                          formatValue(timeout_s) +
                                          " s (is RSI running, sending to this address?)"};
}

// Receives and validates one packet; false with `skip` set for a packet to drop (an empty first one),
// false without for a time-out or a malformed packet (a fault, recorded).
bool RsiArm::receivePacket(char* buf, std::size_t capacity, rsi::RobotState& state, bool& skip) {
  skip = false;
  const bool connected = [&] {
    std::lock_guard<std::mutex> lock(mutex_);
    return connected_;
  }();
  std::size_t n = 0;
  try {
    n = socket_->receive(buf, capacity - 1, connected ? options_.link_timeout_s : 0.05);
  } catch (const LinkError& e) {
    std::lock_guard<std::mutex> lock(mutex_);
    fault(DriverStatus::LinkLost, e.what());
    return false;
  }
  if (n == 0) {
    if (connected) {
      std::lock_guard<std::mutex> lock(mutex_);
      fault(DriverStatus::LinkLost, "no packet from the controller within " +
                                        formatValue(options_.link_timeout_s) + " s; the arm holds");
    }
    skip = !connected;
    return false;
  }
  // Packets queued behind this one (the loop fell behind, or the controller ran before the PC): answer
  // only the newest; a stale IPOC's reply would count as late anyway.
  while (true) {
    std::size_t more = 0;
    try {
      more = socket_->receive(buf, capacity - 1, 0.0);
    } catch (const LinkError&) {
      more = 0;
    }
    if (more == 0) break;
    n = more;
    ++stale_;
  }
  if (!connected && static_cast<int>(n) < options_.first_packet_min_bytes) {
    skip = true;
    return false;
  }
  std::string error;
  const auto parsed = rsi::parseRobotState(std::string_view(buf, n), &error);
  if (!parsed) {
    std::lock_guard<std::mutex> lock(mutex_);
    fault(DriverStatus::ProtocolError, "packet after IPOC " + std::to_string(ipoc_) + " refused: " + error);
    skip = true;  // keep answering valid packets with the hold
    return false;
  }
  state = *parsed;
  return true;
}

// The command of this cycle (mutex_ held): the trajectory's next sample, or the hold; checked against
// the joint, velocity and correction limits (a violation holds and is a fault).
Eigen::VectorXd RsiArm::nextCommand(const rsi::RobotState& state) {
  q_actual_ = toRadians(state.actual);
  if (last_sample_ && trajectory_) {
    trace_.max_tracking_error =
        std::max(trace_.max_tracking_error, (q_actual_ - *last_sample_).cwiseAbs().maxCoeff());
    ++trace_.cycles;
  }
  last_sample_.reset();
  if (hold_) trajectory_.reset();
  Eigen::VectorXd q = q_command_;
  if (trajectory_) {
    const double t = static_cast<double>(++sample_) * options_.cycle_s;
    q = trajectory_->position(std::min(t, trajectory_->duration()));
    if (t >= trajectory_->duration() && end_sent_at_ < 0) end_sent_at_ = static_cast<long>(cycles_);
    last_sample_ = q;
  }
  const Eigen::VectorXd step = (q - q_command_).cwiseAbs();
  for (int k = 0; k < rsi::kNumAxes; ++k) {
    std::string why;
    if (q[k] < arm_->lowerLimits()[k] - 1e-9 || q[k] > arm_->upperLimits()[k] + 1e-9)
      why = "A" + std::to_string(k + 1) + " " + degrees(q[k]) + " deg beyond its joint limits";
    else if (step[k] > arm_->velocityLimits()[k] * options_.cycle_s * (1.0 + 1e-6) + 1e-12)
      why = "A" + std::to_string(k + 1) + " would move " + degrees(step[k]) +
            " deg in one cycle, beyond its " + degrees(arm_->velocityLimits()[k]) + " deg/s";
    else if (std::abs(q[k] - start_rad_[k]) * kDegPerRad > options_.correction_limit_deg)
      why = "A" + std::to_string(k + 1) + " correction " + degrees(q[k] - start_rad_[k]) + " deg beyond " +
            formatValue(options_.correction_limit_deg) + " deg";
    if (!why.empty()) {
      fault(DriverStatus::LimitViolation, why + "; held");
      trajectory_.reset();
      last_sample_.reset();
      return q_command_;
    }
  }
  q_command_ = q;
  return q;
}

void RsiArm::loop() {
  if (options_.realtime_priority) realtime_ = detail::requestRealtimePriority(80);
  std::vector<char> buf(4096);
  while (!quit_) {
    rsi::RobotState state;
    bool skip = false;
    if (!receivePacket(buf.data(), buf.size(), state, skip)) {
      if (skip) continue;
      std::lock_guard<std::mutex> lock(mutex_);
      running_ = false;
      changed_.notify_all();
      return;  // a lost link ends the loop
    }
    const auto t_received = Clock::now();
    rsi::SensorCorrection reply;
    reply.ipoc = state.ipoc;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!connected_) {
        start_rad_ = toRadians(state.setpoint);
        q_command_ = start_rad_;
        connected_ = running_ = true;
      }
      const Eigen::VectorXd q = nextCommand(state);
      for (int k = 0; k < rsi::kNumAxes; ++k) reply.correction[k] = (q[k] - start_rad_[k]) * kDegPerRad;
    }
    try {
      socket_->send(rsi::formatSensorCorrection(reply));
    } catch (const LinkError& e) {
      std::lock_guard<std::mutex> lock(mutex_);
      fault(DriverStatus::LinkLost, e.what());
      running_ = false;
      changed_.notify_all();
      return;
    }
    const double latency = std::chrono::duration<double>(Clock::now() - t_received).count();
    std::lock_guard<std::mutex> lock(mutex_);
    ipoc_ = state.ipoc;
    ++cycles_;
    if (latency > options_.cycle_s) ++late_;
    if (latencies_.size() < (1u << 22)) latencies_.push_back(latency);  // 4.6 h at 4 ms
    changed_.notify_all();
  }
  std::lock_guard<std::mutex> lock(mutex_);
  running_ = false;
  changed_.notify_all();
}

std::optional<std::string> RsiArm::checkTrajectory(const kinematics::JointTrajectory& tr,
                                                   const Eigen::VectorXd& start,
                                                   const std::optional<Eigen::VectorXd>& command) const {
  if (tr.path().numJoints() != rsi::kNumAxes)
    return "a trajectory of " + std::to_string(tr.path().numJoints()) + " joints, expected 6";
  if (start.size() != rsi::kNumAxes) return "no start pose yet (not connected)";
  if (command) {
    const double gap = (tr.position(0.0) - *command).cwiseAbs().maxCoeff();
    if (gap > options_.start_tolerance_rad)
      return "the trajectory starts " + degrees(gap) + " deg away from where the arm is commanded";
  }
  Eigen::VectorXd previous = command ? *command : tr.position(0.0);
  const long n = static_cast<long>(std::ceil(tr.duration() / options_.cycle_s));
  for (long i = 1; i <= n; ++i) {
    const Eigen::VectorXd q = tr.position(std::min(static_cast<double>(i) * options_.cycle_s, tr.duration()));
    for (int k = 0; k < rsi::kNumAxes; ++k) {
      const std::string at =
          "A" + std::to_string(k + 1) + " at t = " + formatValue(i * options_.cycle_s) + " s: ";
      if (q[k] < arm_->lowerLimits()[k] - 1e-9 || q[k] > arm_->upperLimits()[k] + 1e-9)
        return at + degrees(q[k]) + " deg beyond its joint limits";
      if (std::abs(q[k] - previous[k]) > arm_->velocityLimits()[k] * options_.cycle_s * (1.0 + 1e-6) + 1e-12)
        return at + "faster than its " + degrees(arm_->velocityLimits()[k]) + " deg/s";
      if (std::abs(q[k] - start[k]) * kDegPerRad > options_.correction_limit_deg)
        return at + "a correction beyond " + formatValue(options_.correction_limit_deg) +
               " deg of the start pose";
    }
    previous = q;
  }
  return std::nullopt;
}

DriverResult RsiArm::follow(const kinematics::JointTrajectory& trajectory, double timeout_s) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (!fault_.ok()) return fault_;
  if (!connected_ || !running_) return {DriverStatus::NotConnected, describe() + ": not connected"};
  // No trajectory is active: the command holds while the check runs unlocked.
  const Eigen::VectorXd start = start_rad_, command = q_command_;
  lock.unlock();
  if (const auto why = checkTrajectory(trajectory, start, command))
    return {DriverStatus::LimitViolation, describe() + ": " + *why + "; nothing moved"};
  std::optional<kinematics::JointTrajectory> copy(trajectory);  // allocated before the lock
  lock.lock();
  if (!fault_.ok()) return fault_;
  hold_ = false;  // a stop() without a fault holds until the next trajectory
  trajectory_ = std::move(copy);
  sample_ = 0;
  end_sent_at_ = -1;
  trace_ = {};
  last_sample_.reset();
  const Eigen::VectorXd end = trajectory.position(trajectory.duration());
  const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                           std::chrono::duration<double>(trajectory.duration() + timeout_s));
  const bool done = changed_.wait_until(lock, deadline, [&] {
    return !fault_.ok() || !running_ || hold_ ||
           (end_sent_at_ >= 0 && static_cast<long>(cycles_) > end_sent_at_ + 1 &&
            (q_actual_ - end).cwiseAbs().maxCoeff() <= options_.arrival_tolerance_rad);
  });
  trajectory_.reset();
  if (!fault_.ok()) return fault_;
  if (!running_) return {DriverStatus::LinkLost, describe() + ": the loop stopped"};
  if (hold_) return {DriverStatus::EmergencyStopped, describe() + ": stopped; the arm holds"};
  if (!done) {
    hold_ = true;
    return {DriverStatus::Stalled,
            describe() + ": the arm is " + degrees((q_actual_ - end).cwiseAbs().maxCoeff()) +
                " deg from the trajectory's end " + formatValue(timeout_s) + " s after it; held"};
  }
  return DriverResult::success();
}

std::optional<std::string> RsiArm::refuses(const kinematics::JointTrajectory& trajectory) const {
  Eigen::VectorXd start;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    start = start_rad_;
  }
  return checkTrajectory(trajectory, start, std::nullopt);
}

DriverResult RsiArm::readState(ArmState& state) {
  std::lock_guard<std::mutex> lock(mutex_);
  state.q = q_actual_;
  state.q_command = q_command_;
  state.ipoc = ipoc_;
  state.cycles = cycles_;
  state.late = late_;
  state.running = running_;
  if (!connected_) return {DriverStatus::NotConnected, describe() + ": not connected"};
  return DriverResult::success();
}

DriverResult RsiArm::stop() {
  hold_ = true;
  return DriverResult::success();
}

DriverResult RsiArm::health() {
  std::lock_guard<std::mutex> lock(mutex_);
  return fault_;
}

FollowTrace RsiArm::lastTrace() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return trace_;
}

std::vector<double> RsiArm::replyLatencies() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return latencies_;
}

}  // namespace tipgrasp::robot_io
