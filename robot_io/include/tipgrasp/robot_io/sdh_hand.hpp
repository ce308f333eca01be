#pragma once
/// The Schunk SDH's driver: the hand's ASCII protocol (binary frames with CRC16 as an option for the axis
/// commands) over a serial line or TCP (transport.hpp). The connection sequence, the axis order and units,
/// move-and-wait by polling `state`, the firmware's `E<n>` errors as named statuses, retries of garbled
/// replies (docs/hardware.md). Joint values in the hand model's actuated order (SDH axis k is q[k]), rad.

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "tipgrasp/kinematics/hand_model.hpp"
#include "tipgrasp/robot_io/drivers.hpp"
#include "tipgrasp/robot_io/sdh_protocol.hpp"
#include "tipgrasp/robot_io/transport.hpp"

namespace tipgrasp::robot_io {

struct SdhHandOptions {
  /// Silence for this long after a command is a lost link, s (> 0). Default 0.03: the longest reply (9
  /// temperatures) takes 6 ms at 115200 baud; the vendor library also retries silence, this driver does
  /// not (a hand fault must stop the arm within 50 ms).
  double reply_timeout_s = 0.03;
  /// Retries of an exchange whose reply is garbled (does not parse, answers another command, a CRC
  /// error E33), draining stray bytes first, as the vendor library does (≥ 0). Default 3.
  int retries = 3;
  /// Period of the `state` polls of waitForMotion(), s (> 0). Default 0.005.
  double poll_period_s = 0.005;
  /// The connection sequence discards what arrives this long after the first " \r\n", s (≥ 0). Default 0.1.
  double connect_drain_s = 0.1;
  /// The axis commands p, v, pos, vel, state, m, stop, power as binary frames (firmware ≥ 0.0.2.15), with
  /// the CRC16 if binary_crc (RS232). Default off (ASCII works on every firmware).
  bool binary = false;
  bool binary_crc = true;
  /// A motor above this temperature is OverTemperature, °C. Default 70.
  double max_temperature_c = 70.0;
  /// waitForMotion() reads the temperatures this often, s (> 0). Default 0.25.
  double temperature_period_s = 0.25;
  /// Power the axes off when the driver is destroyed (the vendor library's default). Default on.
  bool power_off_on_close = true;
  /// A target the hand echoes back more than this far from what was sent is refused, deg (> 0). Default
  /// 0.01 (the replies' "%.3f" rounds to 0.0005).
  double echo_tolerance_deg = 0.01;
};

/// Throws InvalidArgument naming the first field outside its range.
void checkSdhHandOptions(const SdhHandOptions& options);

class SdhHand : public HandDriver {
 public:
  /// Takes the link; `hand` (7 actuated joints, SDH axis order) must outlive the driver. Call connect()
  /// before anything else. Throws InvalidArgument for a hand with another number of axes.
  SdhHand(std::unique_ptr<ByteStream> link, const kinematics::HandModel& hand, SdhHandOptions options = {});
  ~SdhHand() override;

  /// The connection sequence: " \r\n", discard what arrives within connect_drain_s, `ver`, then the
  /// velocity and acceleration limits and the controller (`vlim`, `alim`, `con`).
  DriverResult connect();
  bool connected() const { return connected_; }
  /// The firmware version `ver` answered ("0.0.3.3").
  const std::string& firmware() const { return firmware_; }
  /// The hand's velocity limits as `vlim` read them, rad/s.
  const Eigen::VectorXd& firmwareVelocityLimits() const { return vlim_; }

  std::string describe() const override;
  int numAxes() const override { return sdh::kNumAxes; }
  DriverResult move(const Eigen::VectorXd& q_target, const Eigen::VectorXd& speed) override;
  DriverResult waitForMotion(double timeout_s, const std::function<bool()>& keep_going = {},
                             double stall_after_s = 0.0) override;
  DriverResult readState(HandState& state, bool with_temperatures) override;
  DriverResult checkHealth() override;
  DriverResult stop() override;
  DriverResult emergencyStop() override;
  DriverResult setPower(bool on) override;

  /// Exchanges made, and retries after garbled replies (for the tests and the bench).
  int exchanges() const { return exchanges_; }
  int retriesMade() const { return retries_made_; }

 private:
  struct Fault;
  template <typename F>
  DriverResult guarded(F&& body);
  /// One ASCII exchange: the reply answering `name` (with `count` numbers unless 0).
  sdh::Reply exchangeAscii(const std::string& command, const std::string& name, std::size_t count);
  std::vector<double> exchangeBinary(const std::string& name, const std::optional<sdh::AxisValues>& values);
  /// One axis command (all axes): binary if enabled, else ASCII; degrees.
  std::vector<double> axisCommand(const std::string& name, const std::optional<std::vector<double>>& values);
  std::optional<std::string> readLine(double timeout_s);
  void drain();
  void send(const std::string& bytes);
  void checkTarget(const Eigen::VectorXd& q_target, const Eigen::VectorXd& speed) const;
  std::vector<double> temperatures();
  [[noreturn]] void failDisabled(const std::vector<double>& states);
  /// The 7 values of `state` as axis states; ProtocolError naming the first that is none.
  static std::vector<sdh::AxisState> axisStates(const std::vector<double>& values);
  /// Throws Stalled for an axis still positioning that has not moved more than `still_deg` for
  /// `stall_after_s`; `seen` and `moved_at` carry each axis's last moving position and its time.
  void checkStall(const std::vector<double>& states, double stall_after_s, double still_deg,
                  std::vector<double>& seen, std::vector<std::chrono::steady_clock::time_point>& moved_at);

  std::unique_ptr<ByteStream> link_;
  const kinematics::HandModel* hand_;
  SdhHandOptions options_;
  std::string in_;
  bool connected_ = false;
  std::string firmware_;
  Eigen::VectorXd vlim_, alim_;
  int exchanges_ = 0, retries_made_ = 0;
};

}  // namespace tipgrasp::robot_io
