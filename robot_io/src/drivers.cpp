#include "tipgrasp/robot_io/drivers.hpp"

namespace tipgrasp::robot_io {

const char* toString(DriverStatus status) {
  switch (status) {
    case DriverStatus::Ok:
      return "ok";
    case DriverStatus::LinkLost:
      return "link_lost";
    case DriverStatus::ProtocolError:
      return "protocol_error";
    case DriverStatus::DeviceError:
      return "device_error";
    case DriverStatus::OverTemperature:
      return "over_temperature";
    case DriverStatus::Stalled:
      return "stalled";
    case DriverStatus::LimitViolation:
      return "limit_violation";
    case DriverStatus::EmergencyStopped:
      return "emergency_stopped";
    case DriverStatus::NotConnected:
      return "not_connected";
  }
  return "unknown";
}

}  // namespace tipgrasp::robot_io
