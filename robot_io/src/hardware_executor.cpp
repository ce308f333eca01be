#include "tipgrasp/robot_io/hardware_executor.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <thread>

#include "tipgrasp/core/error.hpp"

namespace tipgrasp::robot_io {
namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

bool moves(const kinematics::JointTrajectory& tr) {
  return tr.duration() > 0.0 && tr.path().length() > 1e-9;
}

}  // namespace

void checkHardwareOptions(const HardwareOptions& o) {
  requireOption(o.hand_margin_s > 0.0, "HardwareOptions.hand_margin_s", "> 0 s", o.hand_margin_s);
  requireOption(o.arm_margin_s > 0.0, "HardwareOptions.arm_margin_s", "> 0 s", o.arm_margin_s);
  requireOption(o.hand_watch_period_s > 0.0, "HardwareOptions.hand_watch_period_s", "> 0 s",
                o.hand_watch_period_s);
  requireOption(o.hand_stall_s > 0.0, "HardwareOptions.hand_stall_s", "> 0 s", o.hand_stall_s);
  requireOption(o.grasp_detect_rad > 0.0, "HardwareOptions.grasp_detect_rad", "> 0 rad", o.grasp_detect_rad);
  requireOption(o.hand_start_speed_scale > 0.0 && o.hand_start_speed_scale <= 1.0,
                "HardwareOptions.hand_start_speed_scale", "in (0, 1]", o.hand_start_speed_scale);
  requireOption(o.arm_start_tolerance_rad > 0.0, "HardwareOptions.arm_start_tolerance_rad", "> 0 rad",
                o.arm_start_tolerance_rad);
  requireOption(o.return_speed_scale >= 0.0 && o.return_speed_scale <= 1.0,
                "HardwareOptions.return_speed_scale", "in [0, 1]", o.return_speed_scale);
}

Json toJson(const HardwareOptions& o) {
  return Json{{"hand_margin_s", o.hand_margin_s},
              {"arm_margin_s", o.arm_margin_s},
              {"hand_watch_period_s", o.hand_watch_period_s},
              {"hand_stall_s", o.hand_stall_s},
              {"grasp_detect_rad", o.grasp_detect_rad},
              {"hand_start_speed_scale", o.hand_start_speed_scale},
              {"arm_start_tolerance_rad", o.arm_start_tolerance_rad},
              {"return_speed_scale", o.return_speed_scale}};
}

HardwareExecutor::HardwareExecutor(std::shared_ptr<const kinematics::Cell> cell,
                                   const kinematics::HandModel& hand_model, HandDriver& hand, ArmDriver& arm,
                                   const HardwareOptions& options)
    : cell_(std::move(cell)), hand_model_(&hand_model), hand_(&hand), arm_(&arm), options_(options) {
  checkHardwareOptions(options_);
  if (!cell_ || !cell_->arm)
    throw InvalidArgument(describeMismatch("HardwareExecutor", "a cell with an arm", "none"));
  if (hand.numAxes() != hand_model.numActuated() || arm.numJoints() != cell_->arm->numJoints())
    throw InvalidArgument(describeMismatch("HardwareExecutor", "drivers with the models' joint counts",
                                           std::to_string(hand.numAxes()) + " hand axes and " +
                                               std::to_string(arm.numJoints()) + " arm joints"));
}

/// One execution: the request, what has happened, and the steps.
struct HardwareExecutor::Run {
  const HardwareExecutor& ex;
  const ExecutionRequest& request;
  ExecutionResult result;
  HardwareReport report;
  Clock::time_point t0 = Clock::now();
  std::string segment = "connect";
  bool in_hand = false;
  Eigen::VectorXd q_arm, q_hand;  ///< as last read

  void readBoth() {
    ArmState a;
    if (ex.arm_->readState(a).ok() && a.q.size()) q_arm = a.q;
    HandState h;
    if (ex.hand_->readState(h, false).ok()) q_hand = h.q;
  }

  Pose objectPose() const {
    if (in_hand && q_arm.size()) return ex.cell_->X_WH(q_arm) * request.motion->X_HO;
    return result.snapshots.empty() ? request.target.X_WO : result.snapshots.back().X_WO.front();
  }

  void snapshot(const std::string& name) {
    readBoth();
    std::vector<Pose> poses{objectPose()};
    for (const auto& o : request.others) poses.push_back(o.X_WO);
    result.snapshots.push_back({name, since(t0), q_arm, q_hand, poses});
  }

  bool emergencyRequested() const { return ex.emergency_.load(); }

  /// The emergency path: the arm holds, the hand's axes power off.
  bool emergency(Clock::time_point detected = Clock::now()) {
    ex.arm_->stop();
    ex.hand_->emergencyStop();
    report.stop_s = std::chrono::duration<double>(Clock::now() - detected).count();
    report.fault_s = std::chrono::duration<double>(detected - t0).count();
    report.device = "operator";
    report.status = DriverStatus::EmergencyStopped;
    report.segment = segment;
    result.outcome = ExecutionOutcome::EmergencyStopped;
    result.reason = "emergency stop during " + segment + ": the arm holds, the hand's axes are off";
    snapshot("stopped");
    return false;
  }

  /// Stops both devices (the arm first) after `device` failed with `r`, detected at `detected`.
  bool fail(const std::string& device, const DriverResult& r, Clock::time_point detected = Clock::now()) {
    ex.arm_->stop();
    if (device != "hand" || r.status != DriverStatus::LinkLost) ex.hand_->stop();
    report.stop_s = std::chrono::duration<double>(Clock::now() - detected).count();
    report.fault_s = std::chrono::duration<double>(detected - t0).count();
    report.device = device;
    report.status = r.status;
    report.segment = segment;
    result.outcome = ExecutionOutcome::DeviceFault;
    result.reason = device + " " + toString(r.status) + " during " + segment + ": " + r.message;
    snapshot("stopped");
    return false;
  }

  /// Streams an arm trajectory, reading the hand meanwhile.
  bool runArm(const kinematics::JointTrajectory& tr) {
    std::atomic<bool> done{false};
    DriverResult followed;
    std::thread follower([&] {
      followed = ex.arm_->follow(tr, ex.options_.arm_margin_s);
      done = true;
    });
    DriverResult hand_fault;
    Clock::time_point detected;
    while (!done) {
      std::this_thread::sleep_for(std::chrono::duration<double>(ex.options_.hand_watch_period_s));
      if (done) break;
      if (emergencyRequested()) {
        detected = Clock::now();
        ex.arm_->stop();
        follower.join();
        return emergency(detected);
      }
      const auto r = ex.hand_->checkHealth();
      if (!r.ok()) {
        detected = Clock::now();
        ex.arm_->stop();
        hand_fault = r;
        break;
      }
    }
    follower.join();
    const auto trace = ex.arm_->lastTrace();
    report.max_tracking_error = std::max(report.max_tracking_error, trace.max_tracking_error);
    report.arm_cycles += trace.cycles;
    if (!hand_fault.ok()) return fail("hand", hand_fault, detected);
    if (!followed.ok()) return fail("arm", followed);
    return true;
  }

  /// Moves the hand to the trajectory's end, all axes arriving together in its duration, watching the
  /// arm's loop; the close may end against the object.
  bool runHand(const kinematics::JointTrajectory& tr, bool close) {
    const double duration = std::max(tr.duration(), 1e-3);
    const Eigen::VectorXd target = tr.position(tr.duration());
    return moveHand(target, (target - tr.position(0.0)).cwiseAbs() / duration, duration, close);
  }

  bool moveHand(const Eigen::VectorXd& target, Eigen::VectorXd speed, double duration, bool close) {
    const Eigen::VectorXd& vmax = ex.hand_model_->velocityLimits();
    // Every axis gets a speed: one held in the plan may still have to correct a little.
    speed = speed.cwiseMax(0.05 * vmax).cwiseMin(vmax);
    const auto m = ex.hand_->move(target, speed);
    if (!m.ok()) return fail("hand", m);
    DriverResult arm_fault;
    const auto w = ex.hand_->waitForMotion(
        duration + ex.options_.hand_margin_s,
        [&] {
          arm_fault = ex.arm_->health();
          return arm_fault.ok() && !emergencyRequested();
        },
        close ? 0.0 : ex.options_.hand_stall_s);
    if (emergencyRequested()) return emergency();
    if (!arm_fault.ok()) return fail("arm", arm_fault);
    HandState h;
    if (close && (w.ok() || w.status == DriverStatus::Stalled)) {
      const auto r = ex.hand_->readState(h, false);
      if (!r.ok()) return fail("hand", r);
      // Pressing on the object in the pose controller: positioning, but at rest.
      if (!w.ok() && h.qd.cwiseAbs().maxCoeff() > 0.01) return fail("hand", w);
      for (int k = 0; k < h.q.size(); ++k)
        report.grasp_detected |= h.blocked[k] || std::abs(h.q[k] - target[k]) > ex.options_.grasp_detect_rad;
      return true;
    }
    if (!w.ok()) return fail("hand", w);
    return true;
  }

  /// Checks the arm is at the motion's start and every arm segment within the arm driver's limits, and
  /// brings the hand to the start.
  bool start() {
    const auto& first = request.motion->segments.front();
    for (const auto& seg : request.motion->segments)
      if (moves(seg.arm))
        if (const auto why = ex.arm_->refuses(seg.arm)) {
          segment = seg.name;
          return fail("arm", {DriverStatus::LimitViolation, ex.arm_->describe() + ": segment " + seg.name +
                                                                ": " + *why + "; nothing moved"});
        }
    ArmState a;
    const auto r = ex.arm_->readState(a);
    if (!r.ok()) return fail("arm", r);
    const double gap = (a.q - first.arm.position(0.0)).cwiseAbs().maxCoeff();
    if (gap > ex.options_.arm_start_tolerance_rad)
      return fail("arm", {DriverStatus::LimitViolation, ex.arm_->describe() + ": the arm is " +
                                                            formatValue(gap * 180.0 / M_PI) +
                                                            " deg from the motion's start; nothing moved"});
    HandState h;
    const auto hr = ex.hand_->readState(h, false);
    if (!hr.ok()) return fail("hand", hr);
    const Eigen::VectorXd q0 = first.hand.position(0.0);
    const Eigen::VectorXd speed = ex.options_.hand_start_speed_scale * ex.hand_model_->velocityLimits();
    const double duration = ((q0 - h.q).cwiseAbs().cwiseQuotient(speed)).maxCoeff();
    if (duration > 1e-6 && !moveHand(q0, speed, duration * 1.5, false)) return false;
    snapshot("start");
    return true;
  }

  void execute() {
    report = {};
    if (!start()) return;
    const auto& segments = request.motion->segments;
    for (const auto& seg : segments) {
      segment = seg.name;
      if (emergencyRequested()) {
        emergency();
        return;
      }
      in_hand = seg.object_in_hand;
      const bool close = seg.name == "close";
      if (moves(seg.hand) && !runHand(seg.hand, close)) return;
      if (moves(seg.arm) && !runArm(seg.arm)) return;
      if (close && !report.grasp_detected) {
        result.outcome = ExecutionOutcome::NothingGrasped;
        result.reason =
            "the fingers closed to their targets without meeting the object; stopped after the close";
        snapshot("stopped");
        return;
      }
      snapshot(seg.name);
    }
    in_hand = false;
    if (!returnHome()) return;
    result.outcome = ExecutionOutcome::Completed;
    snapshot("end");
  }

  /// The arm's segments in reverse, each path run backwards: from the bin back to the motion's start.
  bool returnHome() {
    const double scale = ex.options_.return_speed_scale;
    if (scale <= 0.0) return true;
    segment = "return";
    const auto& arm = *ex.cell_->arm;
    const auto& segments = request.motion->segments;
    for (auto it = segments.rbegin(); it != segments.rend(); ++it) {
      if (!moves(it->arm)) continue;
      auto waypoints = it->arm.path().waypoints();
      std::reverse(waypoints.begin(), waypoints.end());
      const kinematics::JointTrajectory back(kinematics::JointPath(waypoints), scale * arm.velocityLimits(),
                                             scale * scale * arm.accelerationLimits());
      if (!runArm(back)) return false;
    }
    snapshot("return");
    return true;
  }
};

ExecutionResult HardwareExecutor::execute(const ExecutionRequest& request) const {
  std::lock_guard<std::mutex> lock(mutex_);
  Run run{*this, request, {}, {}, Clock::now(), "connect", false, {}, {}};
  if (!request.motion || !request.motion->planned() || request.motion->segments.empty()) {
    run.result.outcome = ExecutionOutcome::Unreachable;
    run.result.reason = request.motion ? "the motion is not planned: " + request.motion->reason : "no motion";
    return run.result;
  }
  run.execute();
  run.result.hardware = run.report;
  run.result.executed_s = run.result.wall_s = since(run.t0);
  run.result.X_WO_final =
      run.result.snapshots.empty() ? request.target.X_WO : run.result.snapshots.back().X_WO.front();
  return run.result;
}

}  // namespace tipgrasp::robot_io
