#pragma once
/// An emulated Schunk SDH: seven axes with position, velocity and acceleration limits and the hand's
/// joint limits, answering the SDH's ASCII and binary protocol (sdh_protocol.hpp) on any byte stream (a
/// pseudo-terminal, a TCP connection), with faults injected on a schedule. The `tipgrasp-sdh-emulator`
/// executable serves it (docs/hardware.md). Units as on the wire: degrees, degrees/s, degrees/s², °C, s.

#include <array>
#include <atomic>
#include <optional>
#include <string>
#include <vector>

#include "tipgrasp/robot_io/sdh_protocol.hpp"
#include "tipgrasp/robot_io/transport.hpp"

namespace tipgrasp::robot_io {

/// A fault and when it begins: `after_s` seconds after the start of the `move`-th `m` command (1-based).
struct SdhFault {
  enum class Kind {
    Stall,            ///< `axis` stops where it is and keeps reporting "positioning"
    Drop,             ///< the link goes silent (a TCP connection is closed; a serial line stops answering)
    Garble,           ///< every reply from then on is corrupted
    OverTemperature,  ///< the motors read 75 °C, the axes power off, motion commands answer E29
    Slow,             ///< every reply from then on is delayed by `delay_s`
  };
  Kind kind = Kind::Stall;
  int axis = 1;          ///< Stall: 0..6
  int move = 1;          ///< ≥ 1
  double after_s = 0.0;  ///< ≥ 0
  double delay_s = 0.5;  ///< Slow: > 0
};
/// "stall", "drop", "garble", "over_temperature", "slow".
const char* toString(SdhFault::Kind kind);
/// Parses "KIND[:key=value,...]" with keys axis, move, after, delay ("stall:axis=3,move=2,after=0.1");
/// throws InvalidArgument naming what was expected.
SdhFault parseSdhFault(const std::string& text);

/// Something in an axis's way: moving from below `angle_deg` upwards (or from above downwards, per the
/// sign of the approach) the axis stops there and reports "blocked" (an object between the fingers).
struct AxisBlock {
  int axis = 1;
  double angle_deg = 0.0;
};
/// Parses "AXIS:DEG" ("3:25.5"); throws InvalidArgument.
AxisBlock parseAxisBlock(const std::string& text);

struct SdhEmulatorOptions {
  std::vector<SdhFault> faults;
  std::vector<AxisBlock> blocks;
  /// Binary frames carry the CRC16 (RS232); default on.
  bool binary_crc = true;
  /// The motors' temperature while no fault heats them, °C. Default 38.
  double temperature_c = 38.0;
  /// Seconds the firmware takes to answer a command (before any Slow fault). Default 0.001.
  double reply_latency_s = 0.001;
};

/// The hand's state machine: axes advanced in time by advance(), commands answered by handle*(). Not
/// thread-safe.
class SdhEmulator {
 public:
  explicit SdhEmulator(SdhEmulatorOptions options = {});

  /// Advances the axes by dt_s (≥ 0) and starts the faults whose time has come.
  void advance(double dt_s);
  /// The reply to one ASCII command line (without its terminator): one reply line, or "" for a blank line.
  std::string handleLine(std::string_view line);
  /// The reply to one binary request.
  std::vector<std::uint8_t> handleBinary(const sdh::BinaryFrame& request);

  double time() const { return time_; }
  bool dropped() const { return dropped_; }
  bool garbling() const { return garbling_; }
  /// Extra delay of every reply, s (a Slow fault).
  double replyDelay() const;
  const std::array<double, sdh::kNumAxes>& positions() const { return pos_; }
  sdh::AxisState axisState(int axis) const;
  /// Commands answered, `m` commands received.
  int commandsAnswered() const { return answered_; }
  int movesStarted() const { return moves_; }
  /// When each fault began, s of the emulator's time (as advance() counts it), in the order they began.
  const std::vector<double>& faultOnsets() const { return fault_onsets_; }
  const SdhEmulatorOptions& options() const { return options_; }

  /// The joint limits (deg) and the firmware's default velocity and acceleration limits.
  static constexpr std::array<double, sdh::kNumAxes> kMinAngle{0, -90, -90, -90, -90, -90, -90};
  static constexpr std::array<double, sdh::kNumAxes> kMaxAngle{90, 90, 90, 90, 90, 90, 90};
  static constexpr std::array<double, sdh::kNumAxes> kMaxVelocity{80, 100, 100, 100, 100, 100, 100};
  static constexpr std::array<double, sdh::kNumAxes> kMaxAcceleration{5000, 400, 1500, 400, 1500, 400, 1500};

 private:
  std::vector<double> axisQuantity(const std::string& name) const;
  std::optional<std::string> setQuantity(const sdh::Command& c);
  std::string answer(const sdh::Command& c);
  bool overTemperature() const { return hot_; }
  void startMove();
  void stepAxis(int k, double dt);  ///< the axis at time_ on its profile

  SdhEmulatorOptions options_;
  double time_ = 0.0;
  std::array<double, sdh::kNumAxes> pos_{}, vel_{}, target_{}, speed_{}, accel_{}, vlim_{}, alim_{};
  std::array<bool, sdh::kNumAxes> power_{}, moving_{}, blocked_{}, stalled_{};
  int moves_ = 0, answered_ = 0;
  std::vector<double> move_times_;  ///< start time of each `m`
  std::vector<bool> fault_active_;
  std::vector<double> fault_onsets_;
  bool dropped_ = false, garbling_ = false, hot_ = false;
  double delay_ = 0.0;
  int controller_ = 0, profile_ = 0;
  /// Each axis's move since the last `m`: a rest-to-rest trapezoid from `from` along `direction`.
  struct AxisProfile {
    double from = 0.0, direction = 1.0, distance = 0.0, speed = 1.0, acceleration = 1.0, t0 = 0.0;
  };
  std::array<AxisProfile, sdh::kNumAxes> profile_of_{};
};

/// Serves `emulator` on `stream` in real time until `stop` is set or the peer closes the link. Once a
/// Drop fault begins: with `close_on_drop` (a TCP connection) it returns at once for the caller to close
/// the link; else (a serial line) it reads and answers nothing until stopped. Returns why it ended:
/// "stopped", "closed", "dropped".
std::string serveSdh(SdhEmulator& emulator, ByteStream& stream, const std::atomic<bool>& stop,
                     bool close_on_drop);

}  // namespace tipgrasp::robot_io
