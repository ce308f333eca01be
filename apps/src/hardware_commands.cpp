#include "tipgrasp/apps/hardware_commands.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "tipgrasp/core/error.hpp"

namespace tipgrasp::apps {
namespace {

constexpr double kDeg = M_PI / 180.0;

Json degreesJson(const Eigen::VectorXd& q) {
  Json j = Json::array();
  for (Eigen::Index k = 0; k < q.size(); ++k) j.push_back(std::round(q[k] / kDeg * 1000.0) / 1000.0);
  return j;
}

Json failure(Json report, const robot_io::DriverResult& r) {
  report["status"] = robot_io::toString(r.status);
  report["reason"] = r.message;
  return report;
}

}  // namespace

HardwareDevices::HardwareDevices(const HardwarePorts& ports, const kinematics::HandModel* hand,
                                 const kinematics::ArmModel* arm) {
  requireOption(ports.connect_timeout_s > 0.0, "HardwarePorts.connect_timeout_s", "> 0 s",
                ports.connect_timeout_s);
  if (hand && !ports.hand_port.empty()) {
    const auto spec = robot_io::parsePortSpec(ports.hand_port, "--hand-port");
    if (spec.kind == robot_io::PortSpec::Kind::Udp)
      throw InvalidArgument(
          describeMismatch("--hand-port", "tcp://HOST[:PORT] or serial:/dev/...", ports.hand_port));
    hand_ = std::make_unique<robot_io::SdhHand>(robot_io::openStream(spec, ports.connect_timeout_s), *hand,
                                                ports.hand);
    auto r = hand_->connect();
    if (r.ok()) r = hand_->setPower(true);
    if (!r.ok())
      throw robot_io::LinkError("hand: " + std::string(robot_io::toString(r.status)) + ": " + r.message);
  }
  if (arm && !ports.arm_port.empty()) {
    const auto spec = robot_io::parsePortSpec(ports.arm_port, "--arm-port");
    if (spec.kind != robot_io::PortSpec::Kind::Udp)
      throw InvalidArgument(describeMismatch("--arm-port", "udp://ADDRESS:PORT", ports.arm_port));
    arm_ = std::make_unique<robot_io::RsiArm>(std::make_unique<robot_io::UdpSocket>(spec.host, spec.port),
                                              *arm, ports.arm);
    const auto r = arm_->connect(ports.connect_timeout_s);
    if (!r.ok())
      throw robot_io::LinkError("arm: " + std::string(robot_io::toString(r.status)) + ": " + r.message);
  }
}

robot_io::SdhHand& HardwareDevices::hand() const {
  if (!hand_) throw InvalidArgument(describeMismatch("hardware", "a hand (--hand-port)", "none"));
  return *hand_;
}

robot_io::RsiArm& HardwareDevices::arm() const {
  if (!arm_) throw InvalidArgument(describeMismatch("hardware", "an arm (--arm-port)", "none"));
  return *arm_;
}

Json latencySummary(std::vector<double> samples) {
  if (samples.empty()) return Json{{"p50", nullptr}, {"p99", nullptr}, {"max", nullptr}, {"samples", 0}};
  std::sort(samples.begin(), samples.end());
  auto at = [&](double p) {
    return 1e3 * samples[std::min(samples.size() - 1, static_cast<std::size_t>(p * samples.size()))];
  };
  return Json{
      {"p50", at(0.5)}, {"p99", at(0.99)}, {"max", 1e3 * samples.back()}, {"samples", samples.size()}};
}

Json handCheck(const HardwarePorts& ports, const kinematics::HandModel& model, int axis, double degrees) {
  if (axis < 0 || axis >= model.numActuated())
    throw InvalidArgument(describeMismatch(
        "hand-check --axis", "0.." + std::to_string(model.numActuated() - 1), std::to_string(axis)));
  HardwareDevices devices(ports, &model, nullptr);
  auto& hand = devices.hand();
  Json report{{"port", ports.hand_port}, {"firmware", hand.firmware()}, {"axis", axis}};
  robot_io::HandState s;
  auto r = hand.readState(s, true);
  if (!r.ok()) return failure(report, r);
  report["q_deg"] = degreesJson(s.q);
  report["temperatures_c"] = toJson(s.temperatures);
  // Away from the nearer limit, clamped into the range.
  Eigen::VectorXd target = s.q;
  const double up = s.q[axis] + degrees * kDeg, down = s.q[axis] - degrees * kDeg;
  target[axis] = up <= model.upperLimits()[axis] ? up : std::max(down, model.lowerLimits()[axis]);
  const Eigen::VectorXd speed = 0.1 * model.velocityLimits();
  const auto t0 = std::chrono::steady_clock::now();
  r = hand.move(target, speed);
  if (r.ok()) r = hand.waitForMotion(std::abs(target[axis] - s.q[axis]) / speed[axis] + 2.0);
  if (!r.ok()) return failure(report, r);
  report["move_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  robot_io::HandState moved;
  r = hand.readState(moved, false);
  if (!r.ok()) return failure(report, r);
  report["moved_deg"] = (moved.q[axis] - s.q[axis]) / kDeg;
  r = hand.move(s.q, speed);
  if (r.ok()) r = hand.waitForMotion(std::abs(target[axis] - s.q[axis]) / speed[axis] + 2.0);
  report["returned"] = r.ok();
  if (!r.ok()) return failure(report, r);
  report["status"] = "ok";
  report["reason"] = "";
  return report;
}

Json armCheck(const HardwarePorts& ports, const kinematics::ArmModel& model, int joint, double degrees) {
  if (joint < 0 || joint >= model.numJoints())
    throw InvalidArgument(describeMismatch("arm-check --joint", "0.." + std::to_string(model.numJoints() - 1),
                                           std::to_string(joint)));
  HardwareDevices devices(ports, nullptr, &model);
  auto& arm = devices.arm();
  Json report{{"port", ports.arm_port}, {"cycle_s", arm.cycleTime()}, {"joint", joint}};
  robot_io::ArmState s;
  auto r = arm.readState(s);
  if (!r.ok()) return failure(report, r);
  report["q_deg"] = degreesJson(s.q);
  Eigen::VectorXd there = s.q_command;
  const double up = there[joint] + degrees * kDeg;
  there[joint] = up <= model.upperLimits()[joint] ? up : there[joint] - degrees * kDeg;
  const Eigen::VectorXd v = 0.1 * model.velocityLimits(), a = 0.01 * model.accelerationLimits();
  double tracking = 0.0;
  for (const auto& [from, to] : {std::pair{s.q_command, there}, std::pair{there, s.q_command}}) {
    r = arm.follow(kinematics::JointTrajectory(kinematics::JointPath({from, to}), v, a), 2.0);
    tracking = std::max(tracking, arm.lastTrace().max_tracking_error);
    if (!r.ok()) return failure(report, r);
  }
  robot_io::ArmState end;
  arm.readState(end);
  report["moved_deg"] = degrees;
  report["max_tracking_error_deg"] = tracking / kDeg;
  report["latency_ms"] = latencySummary(arm.replyLatencies());
  report["late"] = end.late;
  report["status"] = "ok";
  report["reason"] = "";
  return report;
}

}  // namespace tipgrasp::apps
