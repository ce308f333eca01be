#include "tipgrasp/robot_io/executor.hpp"

namespace tipgrasp::robot_io {

const char* toString(ExecutionOutcome o) {
  switch (o) {
    case ExecutionOutcome::Succeeded:
      return "succeeded";
    case ExecutionOutcome::Unreachable:
      return "unreachable";
    case ExecutionOutcome::TippedBeforeContact:
      return "tipped_before_contact";
    case ExecutionOutcome::Slipped:
      return "slipped";
    case ExecutionOutcome::NotInBin:
      return "not_in_bin";
    case ExecutionOutcome::Completed:
      return "completed";
    case ExecutionOutcome::NothingGrasped:
      return "nothing_grasped";
    case ExecutionOutcome::DeviceFault:
      return "device_fault";
    case ExecutionOutcome::EmergencyStopped:
      return "emergency_stopped";
  }
  return "unknown";
}

Json toJson(const ExecutionResult& r) {
  Json j{{"outcome", toString(r.outcome)},
         {"reason", r.reason},
         {"lift_slip_m", r.lift_slip},
         {"carry_slip_m", r.carry_slip},
         {"push_before_contact_m", r.push_before_contact},
         {"in_bin", r.in_bin},
         {"final_pose", tipgrasp::toJson(r.X_WO_final)},
         {"executed_s", r.executed_s},
         {"wall_s", r.wall_s}};
  if (r.hardware) {
    const auto& h = *r.hardware;
    j["hardware"] = Json{{"device", h.device.empty() ? Json(nullptr) : Json(h.device)},
                         {"status", toString(h.status)},
                         {"segment", h.segment},
                         {"grasp_detected", h.grasp_detected},
                         {"max_tracking_error_deg", h.max_tracking_error * 180.0 / M_PI},
                         {"arm_cycles", h.arm_cycles},
                         {"fault_s", h.fault_s},
                         {"stop_s", h.stop_s}};
  }
  return j;
}

}  // namespace tipgrasp::robot_io
