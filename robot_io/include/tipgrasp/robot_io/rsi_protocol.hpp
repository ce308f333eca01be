#pragma once
/// KUKA RSI's Ethernet packets as pure functions (docs/hardware.md): the controller's state `<Rob>` and
/// the PC's correction `<Sen>`, each parsed strictly (every element and attribute the other side needs
/// present and finite: a missing or malformed one is an error message, never a crash) and formatted.
/// Angles in degrees as on the wire; A1..A6 are the KR5's joints 1..6.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace tipgrasp::robot_io::rsi {

constexpr int kNumAxes = 6;
using AxisDegrees = std::array<double, kNumAxes>;

/// What the controller sends every cycle.
struct RobotState {
  AxisDegrees actual{};    ///< AIPos: the axes' actual angles, deg
  AxisDegrees setpoint{};  ///< ASPos: the setpoints, deg
  long delay = 0;          ///< Delay D: late packets the controller counted
  std::uint64_t ipoc = 0;  ///< IPOC: the controller's time stamp (ms on a KR C4, cycles on a KR C2)
};

/// The PC's answer: an absolute axis correction relative to the pose at RSI's start, and the IPOC of the
/// packet it answers.
struct SensorCorrection {
  AxisDegrees correction{};  ///< AK A1..A6, deg
  std::uint64_t ipoc = 0;
};

/// Parses a `<Rob>` packet: AIPos, ASPos (A1..A6 each), IPOC required; Delay optional (0). Null with
/// `error` naming the missing or malformed part.
std::optional<RobotState> parseRobotState(std::string_view xml, std::string* error);
/// Parses a `<Sen>` packet: AK (A1..A6) and IPOC required.
std::optional<SensorCorrection> parseSensorCorrection(std::string_view xml, std::string* error);

/// `<Rob TYPE="KUKA">` with RIst/RSol zero (unused), AIPos, ASPos, Delay and IPOC; "%.4f" angles.
std::string formatRobotState(const RobotState& state);
/// `<Sen Type="ImFree"><AK A1=".." .. A6=".." /><IPOC>n</IPOC></Sen>`; "%.6f" angles.
std::string formatSensorCorrection(const SensorCorrection& correction);

}  // namespace tipgrasp::robot_io::rsi
