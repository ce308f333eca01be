#pragma once
/// A simulated KUKA controller running RSI (docs/hardware.md): every cycle it sends its state `<Rob>` to
/// the PC, waits for the PC's `<Sen>` until the next cycle, applies the correction within the arm's
/// velocity limits, and advances IPOC by the cycle (ms, or 1 for a KR C2). It counts replies that come
/// late or answer another IPOC, and stops RSI at the limit or on a correction beyond the monitor, as the
/// controller does. The `tipgrasp-rsi-simulator` executable serves it. Angles in degrees, times in s.

#include <atomic>
#include <string>
#include <vector>

#include "tipgrasp/robot_io/rsi_protocol.hpp"
#include "tipgrasp/robot_io/transport.hpp"

namespace tipgrasp::robot_io {

/// A fault of the controller's side, beginning `after_s` seconds after RSI's start.
struct RsiFault {
  enum class Kind {
    Drop,     ///< the controller sends nothing more (a pulled cable, a controller stop)
    Garble,   ///< every packet from then on is cut short (not XML)
    Missing,  ///< every packet from then on lacks its <IPOC>
  };
  Kind kind = Kind::Drop;
  double after_s = 0.0;
};
/// "drop", "garble", "missing".
const char* toString(RsiFault::Kind kind);
/// Parses "KIND[:after=S]"; throws InvalidArgument.
RsiFault parseRsiFault(const std::string& text);

struct RsiSimulatorOptions {
  /// The cycle, s (> 0). Default 0.004 (KR C4 IPO_FAST).
  double cycle_s = 0.004;
  /// IPOC advances by 1 per cycle (a KR C2) instead of the cycle in ms. Default off.
  bool ipoc_counts_cycles = false;
  /// The pose at RSI's start, deg. Default (0, −90, 90, 0, 90, 0).
  rsi::AxisDegrees start{0.0, -90.0, 90.0, 0.0, 90.0, 0.0};
  /// Each axis's speed limit, deg/s (> 0). Default 200 (every axis).
  rsi::AxisDegrees max_speed{200.0, 200.0, 200.0, 200.0, 200.0, 200.0};
  /// RSI stops after this many cycles without a reply of their IPOC in time (late, or only replies with
  /// another IPOC): the RSI object's Timeout. Default 100.
  int late_limit = 100;
  /// RSI stops on a correction beyond this, deg (AXISCORRMON). Default 90.
  double monitor_deg = 90.0;
  /// Count late replies only once the PC has answered once (a KRL program that switches RSI's corrections
  /// on when the PC is up); else from the first packet, as a running RSI does. Default off.
  bool wait_for_pc = false;
  /// Send an empty <Rob> before the first state (older RSI versions do). Default off.
  bool empty_first = false;
  std::vector<RsiFault> faults;
  /// Stop after this long, s (0: until stopped). Default 0.
  double duration_s = 0.0;
  /// Run the cycle loop with SCHED_FIFO priority 90 if the OS grants it (a controller's cycle is hard real
  /// time; the simulator's own lateness would count against the PC). Default on.
  bool realtime_priority = true;
};

/// One cycle as the controller saw it.
struct RsiCycle {
  double t = 0.0;  ///< since RSI's start, s
  std::uint64_t ipoc = 0;
  rsi::AxisDegrees actual{};  ///< after this cycle's correction
  bool answered = false;      ///< the reply came in time with this cycle's IPOC
  double reply_s = -1.0;      ///< from sending the state to the reply's arrival, s (-1: none in time)
};

class RsiSimulator {
 public:
  /// `socket` must have its peer set to the PC's address (UdpSocket::setPeer) and outlive the simulator.
  RsiSimulator(UdpSocket& socket, RsiSimulatorOptions options);
  /// Runs in real time until `stop`, the duration, a Drop fault, or RSI stopping. Returns why:
  /// "stopped", "duration", "dropped", or "rsi stopped: ..." with the controller's reason.
  std::string run(const std::atomic<bool>& stop);

  const std::vector<RsiCycle>& cycles() const { return cycles_; }
  /// Cycles without a reply of their IPOC in time (the Delay RSI reports), and replies that came with
  /// another cycle's IPOC.
  long late() const { return late_; }
  long wrongIpoc() const { return wrong_ipoc_; }
  long malformed() const { return malformed_; }

 private:
  std::string runCycles(const std::atomic<bool>& stop);
  bool awaitReply(std::uint64_t ipoc, double deadline_s, rsi::SensorCorrection& reply);
  void sendState(double elapsed, const rsi::RobotState& state);

  UdpSocket* socket_;
  RsiSimulatorOptions options_;
  std::vector<RsiCycle> cycles_;
  long late_ = 0, wrong_ipoc_ = 0, malformed_ = 0;
  bool answered_once_ = false;
};

}  // namespace tipgrasp::robot_io
