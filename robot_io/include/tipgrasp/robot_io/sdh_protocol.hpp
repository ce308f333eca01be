#pragma once
/// The Schunk SDH's wire protocol as pure functions: ASCII command lines and replies, the binary frames
/// with their CRC16, the axis states and the firmware's error codes (docs/hardware.md). Both the client
/// (sdh_hand.hpp) and the emulator (sdh_emulator.hpp) speak through these, so that each side's parser is
/// fed what the other formats. Units on the wire: degrees, degrees/s, degrees/s², amperes, °C.

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace tipgrasp::robot_io::sdh {

/// The SDH's axes: 0 the knuckle (two fingers in opposite directions), 1–2 finger 2, 3–4 the thumb, 5–6
/// finger 1; SDH axis k is the hand model's actuated coordinate q[k] (datasets/hands/sdh/sdh.hand.json).
constexpr int kNumAxes = 7;

/// An axis's state as `state` reports it.
enum class AxisState : int {
  Idle = 0,
  Positioning = 1,
  SpeedMode = 2,
  NotInitialised = 3,
  BlockedForward = 4,
  BlockedBackward = 5,
  Disabled = 6,
  LimitReached = 7,
};
/// "idle", "positioning", "speed_mode", "not_initialised", "blocked_forward", "blocked_backward",
/// "disabled", "limit_reached"; "state_<n>" for another value.
std::string toString(AxisState state);
/// The state with code `value` (0..7), or null.
std::optional<AxisState> axisStateFromValue(double value);
/// Still moving: positioning or in speed mode (what a move-and-wait polls for).
bool isMoving(AxisState state);

/// Firmware error codes of `E<n>` replies that the client names.
constexpr int kErrorAxisDisabled = 28;
constexpr int kErrorOverTemperature = 29;
constexpr int kErrorCrc = 33;
/// "axis_disabled" (28), "over_temperature" (29), "crc_error" (33), else "firmware_error_<n>".
std::string errorName(int code);

// ---- ASCII ------------------------------------------------------------------------------------------------

/// "name\r\n": reads a value of every axis (or a scalar like `ver`, `m`).
std::string formatQuery(std::string_view name);
/// "name(axis)\r\n".
std::string formatAxisQuery(std::string_view name, int axis);
/// "name=v0,...,vn\r\n", each "%.3f" (the firmware reads %lf; 1 mdeg is below the axes' resolution).
std::string formatSetAll(std::string_view name, const std::vector<double>& values);
/// "name(axis)=%12.3f\r\n".
std::string formatSetAxis(std::string_view name, int axis, double value);

/// One line from the hand.
struct Reply {
  enum class Kind {
    Values,     ///< "NAME=..." or "NAME(i)=...": `name`, `axis`, `text`, and `values` if all numeric
    Error,      ///< "E<n>": `error_code`
    Debug,      ///< "@...": firmware debug output, to be skipped
    Empty,      ///< nothing but whitespace
    Malformed,  ///< none of those: `text` holds the line
  };
  Kind kind = Kind::Malformed;
  std::string name;         ///< upper case, as sent back
  std::optional<int> axis;  ///< "(i)" if present
  std::string text;         ///< everything after '=' (Values), the line (Malformed, Debug)
  /// The comma-separated values, if every one is a finite number ("VER=0.0.3.3" has none).
  std::optional<std::vector<double>> values;
  int error_code = 0;
};
/// Parses one line without its terminator (surrounding "\r\n" and spaces are stripped). Never throws.
Reply parseReply(std::string_view line);

/// One line to the hand, as the emulator reads it.
struct Command {
  std::string name;         ///< lower case, e.g. "p", "tpap", "selgrip"
  std::optional<int> axis;  ///< "(i)"
  bool assignment = false;  ///< "name=..." or "name(i)=..."
  std::vector<double> values;
};
/// Parses one command line (without "\r\n"). Null with `error` set for a line that is not
/// `name[(i)][=v,...]` with a lower-case name and finite numbers; an empty line gives null and no error.
std::optional<Command> parseCommand(std::string_view line, std::string* error);

/// "NAME=v0,...\r\n" / "NAME(i)=v\r\n" with "%.3f" values; "E<n>\r\n".
std::string formatValuesReply(std::string_view name, std::optional<int> axis,
                              const std::vector<double>& values);
std::string formatErrorReply(int code);

// ---- binary -----------------------------------------------------------------------------------------------

/// Binary command codes (≥ 128; an ASCII line never starts with one).
namespace binary {
constexpr std::uint8_t kV = 128, kVel = 129, kRvel = 130, kPos = 131, kState = 132, kP = 133, kA = 134,
                       kM = 135, kStop = 136, kVp = 137, kCon = 138, kTpap = 139, kTvav = 140, kIlim = 163,
                       kPower = 164;
}  // namespace binary
/// The ASCII name of a binary command ("pos" for 131), or "" for a code this side does not know.
std::string binaryCommandName(std::uint8_t code);
/// The binary code of an ASCII axis command ("p" → 133), or null.
std::optional<std::uint8_t> binaryCommandCode(std::string_view name);

/// CRC16 as the SDH computes it over RS232: start 0xFFFF, per byte `crc = (crc >> 8) ^ T[(crc ^ b) & 0xFF]`,
/// T the table of the CCITT polynomial 0x1021 in its bit-reflected form (0x8408); no final XOR (the
/// catalogue's CRC-16/MCRF4XX).
std::uint16_t crc16(const std::uint8_t* data, std::size_t size, std::uint16_t crc = 0xFFFF);

using AxisValues = std::array<float, kNumAxes>;

/// A request: code, nbytes, nparam (7 with values, 0 for a query), the floats little-endian, the CRC.
std::vector<std::uint8_t> encodeRequest(std::uint8_t code, const std::optional<AxisValues>& values,
                                        bool with_crc);
/// A response: code, nbytes, nparam (7), status (0 OK), 7 floats, the CRC (32 bytes, 34 with the CRC).
std::vector<std::uint8_t> encodeResponse(std::uint8_t code, std::uint8_t status, const AxisValues& values,
                                         bool with_crc);

struct BinaryFrame {
  std::uint8_t code = 0;
  std::uint8_t status = 0;  ///< responses only
  std::optional<AxisValues> values;
};
enum class DecodeStatus {
  Complete,  ///< a frame: `consumed` bytes of the input
  NeedMore,  ///< a prefix of a frame
  Invalid,   ///< not a frame: bad code, length, parameter count or CRC (`error` says which)
};
struct Decoded {
  DecodeStatus status = DecodeStatus::NeedMore;
  BinaryFrame frame;
  std::size_t consumed = 0;
  std::string error;
};
/// Decodes a request or a response at the start of `bytes` (`is_response` selects which layout). Never
/// throws; never reads past `bytes`.
Decoded decodeFrame(const std::uint8_t* bytes, std::size_t size, bool is_response, bool with_crc);

}  // namespace tipgrasp::robot_io::sdh
