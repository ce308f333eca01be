#include "tipgrasp/robot_io/sdh_hand.hpp"

#include <chrono>
#include <cmath>
#include <thread>

#include "tipgrasp/core/error.hpp"

namespace tipgrasp::robot_io {
namespace {

using Clock = std::chrono::steady_clock;
constexpr double kDegPerRad = 180.0 / M_PI;

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::string upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

std::string withoutTerminator(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
  return s;
}

std::string degrees(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", v);
  return buf;
}

}  // namespace

struct SdhHand::Fault {
  DriverStatus status;
  std::string message;
};

void checkSdhHandOptions(const SdhHandOptions& o) {
  requireOption(o.reply_timeout_s > 0.0, "SdhHandOptions.reply_timeout_s", "> 0 s", o.reply_timeout_s);
  requireOption(o.retries >= 0, "SdhHandOptions.retries", ">= 0", o.retries);
  requireOption(o.poll_period_s > 0.0, "SdhHandOptions.poll_period_s", "> 0 s", o.poll_period_s);
  requireOption(o.connect_drain_s >= 0.0, "SdhHandOptions.connect_drain_s", ">= 0 s", o.connect_drain_s);
  requireOption(o.temperature_period_s > 0.0, "SdhHandOptions.temperature_period_s", "> 0 s",
                o.temperature_period_s);
  requireOption(o.echo_tolerance_deg > 0.0, "SdhHandOptions.echo_tolerance_deg", "> 0 deg",
                o.echo_tolerance_deg);
  requireOption(std::isfinite(o.max_temperature_c), "SdhHandOptions.max_temperature_c", "finite",
                o.max_temperature_c);
}

SdhHand::SdhHand(std::unique_ptr<ByteStream> link, const kinematics::HandModel& hand, SdhHandOptions options)
    : link_(std::move(link)), hand_(&hand), options_(options) {
  checkSdhHandOptions(options_);
  if (!link_) throw InvalidArgument(describeMismatch("SdhHand", "a link", "none"));
  if (hand.numActuated() != sdh::kNumAxes)
    throw InvalidArgument(describeMismatch("SdhHand " + hand.source(),
                                           "a hand of 7 actuated joints (the SDH)",
                                           std::to_string(hand.numActuated())));
  vlim_ = hand.velocityLimits();
  alim_ = hand.accelerationLimits();
}

SdhHand::~SdhHand() {
  if (connected_ && options_.power_off_on_close) setPower(false);
}

std::string SdhHand::describe() const {
  return "hand sdh " + link_->describe();
}

template <typename F>
DriverResult SdhHand::guarded(F&& body) {
  try {
    body();
    return DriverResult::success();
  } catch (const Fault& f) {
    if (f.status == DriverStatus::LinkLost) connected_ = false;
    return {f.status, describe() + ": " + f.message};
  } catch (const LinkError& e) {
    connected_ = false;
    return {DriverStatus::LinkLost, describe() + ": " + e.what()};
  }
}

void SdhHand::send(const std::string& bytes) {
  link_->write(bytes, options_.reply_timeout_s);
}

void SdhHand::drain() {
  in_.clear();
  char buf[256];
  while (link_->read(buf, sizeof buf, 0.0) > 0) {
  }
}

std::optional<std::string> SdhHand::readLine(double timeout_s) {
  const auto t0 = Clock::now();
  while (true) {
    const auto nl = in_.find('\n');
    if (nl != std::string::npos) {
      std::string line = in_.substr(0, nl);
      in_.erase(0, nl + 1);
      return line;
    }
    const double left = timeout_s - since(t0);
    if (left <= 0.0) return std::nullopt;
    char buf[256];
    const std::size_t n = link_->read(buf, sizeof buf, left);
    in_.append(buf, n);
  }
}

sdh::Reply SdhHand::exchangeAscii(const std::string& command, const std::string& name, std::size_t count) {
  const std::string expected = upper(name);
  std::string last;
  for (int attempt = 0; attempt <= options_.retries; ++attempt) {
    if (attempt > 0) ++retries_made_;
    drain();
    send(command);
    ++exchanges_;
    const auto t0 = Clock::now();
    bool garbled = false;
    while (!garbled) {
      const auto line = readLine(options_.reply_timeout_s - since(t0));
      if (!line)
        throw Fault{DriverStatus::LinkLost, "no reply to '" + withoutTerminator(command) + "' within " +
                                                formatValue(options_.reply_timeout_s) + " s"};
      const auto r = sdh::parseReply(*line);
      if (r.kind == sdh::Reply::Kind::Debug || r.kind == sdh::Reply::Kind::Empty) continue;
      if (r.kind == sdh::Reply::Kind::Error) {
        std::string what = "'" + withoutTerminator(command);
        what += "' answered E";
        what += std::to_string(r.error_code);
        what += " (" + sdh::errorName(r.error_code) + ")";
        if (r.error_code == sdh::kErrorCrc) {
          last = what;
          garbled = true;
          continue;
        }
        throw Fault{r.error_code == sdh::kErrorOverTemperature ? DriverStatus::OverTemperature
                                                               : DriverStatus::DeviceError,
                    what};
      }
      const bool fits = r.kind == sdh::Reply::Kind::Values && r.name == expected && !r.axis &&
                        (count == 0 || (r.values && r.values->size() == count));
      if (fits) return r;
      last = "garbled reply '" + r.text.substr(0, 60) + "' to '" + withoutTerminator(command) + "'";
      garbled = true;
    }
  }
  throw Fault{DriverStatus::ProtocolError,
              last + " after " + std::to_string(options_.retries + 1) + " tries"};
}

std::vector<double> SdhHand::exchangeBinary(const std::string& name,
                                            const std::optional<sdh::AxisValues>& values) {
  const auto code = sdh::binaryCommandCode(name);
  if (!code) throw Fault{DriverStatus::ProtocolError, "no binary form of '" + name + "'"};
  const auto request = sdh::encodeRequest(*code, values, options_.binary_crc);
  std::string last;
  for (int attempt = 0; attempt <= options_.retries; ++attempt) {
    if (attempt > 0) ++retries_made_;
    drain();
    send(std::string(request.begin(), request.end()));
    ++exchanges_;
    const auto t0 = Clock::now();
    while (true) {
      const auto d = sdh::decodeFrame(reinterpret_cast<const std::uint8_t*>(in_.data()), in_.size(), true,
                                      options_.binary_crc);
      if (d.status == sdh::DecodeStatus::Complete && d.frame.code == *code) {
        in_.erase(0, d.consumed);
        if (d.frame.status == sdh::kErrorOverTemperature)
          throw Fault{DriverStatus::OverTemperature,
                      "binary '" + name + "' answered status 29 (over_temperature)"};
        if (d.frame.status != 0)
          throw Fault{DriverStatus::DeviceError, "binary '" + name + "' answered status " +
                                                     std::to_string(d.frame.status) + " (" +
                                                     sdh::errorName(d.frame.status) + ")"};
        return std::vector<double>(d.frame.values->begin(), d.frame.values->end());
      }
      if (d.status != sdh::DecodeStatus::NeedMore) {
        last = "garbled binary reply to '" + name +
               "': " + (d.status == sdh::DecodeStatus::Invalid ? d.error : "another command's");
        break;
      }
      const double left = options_.reply_timeout_s - since(t0);
      char buf[256];
      const std::size_t n = left > 0.0 ? link_->read(buf, sizeof buf, left) : 0;
      if (n == 0)
        throw Fault{DriverStatus::LinkLost, "no binary reply to '" + name + "' within " +
                                                formatValue(options_.reply_timeout_s) + " s"};
      in_.append(buf, n);
    }
  }
  throw Fault{DriverStatus::ProtocolError,
              last + " after " + std::to_string(options_.retries + 1) + " tries"};
}

std::vector<double> SdhHand::axisCommand(const std::string& name,
                                         const std::optional<std::vector<double>>& values) {
  if (options_.binary && sdh::binaryCommandCode(name) && name != "m" && name != "stop") {
    std::optional<sdh::AxisValues> v;
    if (values) {
      v.emplace();
      for (int k = 0; k < sdh::kNumAxes; ++k) (*v)[k] = static_cast<float>((*values)[k]);
    }
    return exchangeBinary(name, v);
  }
  const std::string line = values ? sdh::formatSetAll(name, *values) : sdh::formatQuery(name);
  return *exchangeAscii(line, name, sdh::kNumAxes).values;
}

DriverResult SdhHand::connect() {
  return guarded([&] {
    send(" \r\n");
    const auto t0 = Clock::now();
    char buf[256];
    while (since(t0) < options_.connect_drain_s)
      link_->read(buf, sizeof buf, options_.connect_drain_s - since(t0));
    in_.clear();
    firmware_ = exchangeAscii(sdh::formatQuery("ver"), "ver", 0).text;
    if (firmware_.empty())
      throw Fault{DriverStatus::ProtocolError, "no firmware version in the reply to 'ver'"};
    const auto vlim = *exchangeAscii(sdh::formatQuery("vlim"), "vlim", sdh::kNumAxes).values;
    const auto alim = *exchangeAscii(sdh::formatQuery("alim"), "alim", sdh::kNumAxes).values;
    exchangeAscii(sdh::formatQuery("con"), "con", 1);
    for (int k = 0; k < sdh::kNumAxes; ++k) {
      vlim_[k] = std::min(hand_->velocityLimits()[k], vlim[k] / kDegPerRad);
      alim_[k] = std::min(hand_->accelerationLimits()[k], alim[k] / kDegPerRad);
    }
    connected_ = true;
  });
}

void SdhHand::checkTarget(const Eigen::VectorXd& q, const Eigen::VectorXd& speed) const {
  if (q.size() != sdh::kNumAxes || speed.size() != sdh::kNumAxes)
    throw Fault{DriverStatus::LimitViolation, "a move needs 7 targets and 7 speeds, got " +
                                                  std::to_string(q.size()) + " and " +
                                                  std::to_string(speed.size())};
  constexpr double tol = 1e-6;
  for (int k = 0; k < sdh::kNumAxes; ++k) {
    const double lo = hand_->lowerLimits()[k], hi = hand_->upperLimits()[k];
    if (!std::isfinite(q[k]) || q[k] < lo - tol || q[k] > hi + tol)
      throw Fault{DriverStatus::LimitViolation, "axis " + std::to_string(k) + " target " +
                                                    degrees(q[k] * kDegPerRad) + " deg outside its limits [" +
                                                    degrees(lo * kDegPerRad) + ", " +
                                                    degrees(hi * kDegPerRad) + "] deg; nothing moved"};
    if (!std::isfinite(speed[k]) || speed[k] < 0.0 || speed[k] > vlim_[k] * (1.0 + 1e-9))
      throw Fault{DriverStatus::LimitViolation,
                  "axis " + std::to_string(k) + " speed " + degrees(speed[k] * kDegPerRad) +
                      " deg/s outside [0, " + degrees(vlim_[k] * kDegPerRad) + "] deg/s; nothing moved"};
  }
}

DriverResult SdhHand::move(const Eigen::VectorXd& q_target, const Eigen::VectorXd& speed) {
  if (!connected_) return {DriverStatus::NotConnected, describe() + ": not connected"};
  return guarded([&] {
    checkTarget(q_target, speed);
    const auto pos = axisCommand("pos", std::nullopt);
    std::vector<double> target(sdh::kNumAxes), v(sdh::kNumAxes);
    for (int k = 0; k < sdh::kNumAxes; ++k) {
      target[k] = q_target[k] * kDegPerRad;
      v[k] = speed[k] * kDegPerRad;
      if (std::abs(target[k] - pos[k]) > options_.echo_tolerance_deg && v[k] <= 0.0)
        throw Fault{DriverStatus::LimitViolation, "axis " + std::to_string(k) + " must move " +
                                                      degrees(target[k] - pos[k]) + " deg at speed 0"};
    }
    const auto v_set = axisCommand("v", v);
    const auto p_set = axisCommand("p", target);
    for (int k = 0; k < sdh::kNumAxes; ++k) {
      if (std::abs(p_set[k] - target[k]) > options_.echo_tolerance_deg ||
          std::abs(v_set[k] - v[k]) > options_.echo_tolerance_deg)
        throw Fault{DriverStatus::DeviceError, "axis " + std::to_string(k) + " took target " +
                                                   degrees(p_set[k]) + " deg at " + degrees(v_set[k]) +
                                                   " deg/s, not the " + degrees(target[k]) + " deg at " +
                                                   degrees(v[k]) + " deg/s sent"};
    }
    exchangeAscii(sdh::formatQuery("m"), "m", 1);
  });
}

std::vector<double> SdhHand::temperatures() {
  const auto r = exchangeAscii(sdh::formatQuery("temp"), "temp", 0);
  if (!r.values || r.values->size() < static_cast<std::size_t>(sdh::kNumAxes))
    throw Fault{DriverStatus::ProtocolError,
                "'temp' answered '" + r.text.substr(0, 60) + "', not 7+ numbers"};
  return *r.values;
}

void SdhHand::failDisabled(const std::vector<double>& states) {
  std::string axes;
  for (int k = 0; k < sdh::kNumAxes; ++k)
    if (states[k] == static_cast<double>(sdh::AxisState::Disabled))
      axes += (axes.empty() ? "" : ", ") + std::to_string(k);
  const auto t = temperatures();
  for (std::size_t k = 0; k < t.size() && k < static_cast<std::size_t>(sdh::kNumAxes); ++k)
    if (t[k] > options_.max_temperature_c)
      throw Fault{DriverStatus::OverTemperature, "axes " + axes + " disabled; motor " + std::to_string(k) +
                                                     " at " + formatValue(t[k]) + " C (limit " +
                                                     formatValue(options_.max_temperature_c) + " C)"};
  throw Fault{DriverStatus::DeviceError, "axes " + axes + " disabled (powered off)"};
}

DriverResult SdhHand::waitForMotion(double timeout_s, const std::function<bool()>& keep_going,
                                    double stall_after_s) {
  if (!connected_) return {DriverStatus::NotConnected, describe() + ": not connected"};
  return guarded([&] {
    const auto t0 = Clock::now();
    auto last_temperature = t0;
    // Stall detection: where each axis was when it last moved more than kStillDeg, and when.
    constexpr double kStillDeg = 0.05;
    std::vector<double> seen;
    std::vector<Clock::time_point> moved_at(sdh::kNumAxes, t0);
    while (true) {
      const auto states = axisCommand("state", std::nullopt);
      const auto axes = axisStates(states);
      bool moving = false, disabled = false;
      std::string still;
      for (int k = 0; k < sdh::kNumAxes; ++k) {
        if (sdh::isMoving(axes[k])) moving = true, still += (still.empty() ? "" : ", ") + std::to_string(k);
        if (axes[k] == sdh::AxisState::Disabled) disabled = true;
      }
      if (disabled) failDisabled(states);
      if (!moving) return;
      if (stall_after_s > 0.0) checkStall(states, stall_after_s, kStillDeg, seen, moved_at);
      if (since(last_temperature) >= options_.temperature_period_s) {
        last_temperature = Clock::now();
        const auto t = temperatures();
        for (std::size_t k = 0; k < t.size() && k < static_cast<std::size_t>(sdh::kNumAxes); ++k)
          if (t[k] > options_.max_temperature_c) {
            exchangeAscii(sdh::formatQuery("stop"), "stop", 0);
            throw Fault{DriverStatus::OverTemperature,
                        "motor " + std::to_string(k) + " at " + formatValue(t[k]) + " C (limit " +
                            formatValue(options_.max_temperature_c) + " C); stopped"};
          }
      }
      if (keep_going && !keep_going())
        throw Fault{DriverStatus::EmergencyStopped, "the wait for axes " + still + " was abandoned"};
      if (since(t0) >= timeout_s) {
        const auto pos = axisCommand("pos", std::nullopt);
        const auto target = axisCommand("p", std::nullopt);
        std::string where;
        for (int k = 0; k < sdh::kNumAxes; ++k)
          if (sdh::isMoving(*sdh::axisStateFromValue(states[k])))
            where += " axis " + std::to_string(k) + " at " + degrees(pos[k]) + " deg (target " +
                     degrees(target[k]) + ")";
        throw Fault{DriverStatus::Stalled,
                    "axes " + still + " still moving after " + formatValue(timeout_s) + " s:" + where};
      }
      std::this_thread::sleep_for(std::chrono::duration<double>(options_.poll_period_s));
    }
  });
}

void SdhHand::checkStall(const std::vector<double>& states, double stall_after_s, double still_deg,
                         std::vector<double>& seen, std::vector<Clock::time_point>& moved_at) {
  const auto pos = axisCommand("pos", std::nullopt);
  const auto now = Clock::now();
  if (seen.empty()) seen = pos;
  for (int k = 0; k < sdh::kNumAxes; ++k) {
    if (std::abs(pos[k] - seen[k]) > still_deg || !sdh::isMoving(*sdh::axisStateFromValue(states[k]))) {
      seen[k] = pos[k];
      moved_at[k] = now;
    } else if (std::chrono::duration<double>(now - moved_at[k]).count() > stall_after_s) {
      const auto target = axisCommand("p", std::nullopt);
      throw Fault{DriverStatus::Stalled, "axis " + std::to_string(k) + " has not moved for " +
                                             formatValue(stall_after_s) + " s at " + degrees(pos[k]) +
                                             " deg (target " + degrees(target[k]) + ")"};
    }
  }
}

DriverResult SdhHand::readState(HandState& state, bool with_temperatures) {
  if (!connected_) return {DriverStatus::NotConnected, describe() + ": not connected"};
  return guarded([&] {
    const auto pos = axisCommand("pos", std::nullopt);
    const auto vel = axisCommand("vel", std::nullopt);
    const auto states = axisCommand("state", std::nullopt);
    state.q.resize(sdh::kNumAxes);
    state.qd.resize(sdh::kNumAxes);
    state.moving.assign(sdh::kNumAxes, false);
    state.blocked.assign(sdh::kNumAxes, false);
    const auto axes = axisStates(states);
    for (int k = 0; k < sdh::kNumAxes; ++k) {
      state.q[k] = pos[k] / kDegPerRad;
      state.qd[k] = vel[k] / kDegPerRad;
      state.moving[k] = sdh::isMoving(axes[k]);
      state.blocked[k] =
          axes[k] == sdh::AxisState::BlockedForward || axes[k] == sdh::AxisState::BlockedBackward;
    }
    state.temperatures.resize(0);
    if (with_temperatures) {
      const auto t = temperatures();
      state.temperatures = Eigen::Map<const Eigen::VectorXd>(t.data(), static_cast<Eigen::Index>(t.size()));
    }
  });
}

std::vector<sdh::AxisState> SdhHand::axisStates(const std::vector<double>& values) {
  std::vector<sdh::AxisState> out;
  for (int k = 0; k < sdh::kNumAxes; ++k) {
    const auto s = sdh::axisStateFromValue(values[k]);
    if (!s)
      throw Fault{DriverStatus::ProtocolError,
                  "axis " + std::to_string(k) + " state " + formatValue(values[k])};
    out.push_back(*s);
  }
  return out;
}

DriverResult SdhHand::checkHealth() {
  if (!connected_) return {DriverStatus::NotConnected, describe() + ": not connected"};
  return guarded([&] {
    const auto states = axisCommand("state", std::nullopt);
    for (const auto a : axisStates(states))
      if (a == sdh::AxisState::Disabled) failDisabled(states);
  });
}

DriverResult SdhHand::stop() {
  if (!connected_) return {DriverStatus::NotConnected, describe() + ": not connected"};
  return guarded([&] { exchangeAscii(sdh::formatQuery("stop"), "stop", 0); });
}

DriverResult SdhHand::emergencyStop() {
  if (!connected_) return {DriverStatus::NotConnected, describe() + ": not connected"};
  return guarded([&] {
    axisCommand("power", std::vector<double>(sdh::kNumAxes, 0.0));
    auto pos = axisCommand("pos", std::nullopt);
    for (int k = 0; k < sdh::kNumAxes; ++k)
      pos[k] = std::clamp(pos[k], hand_->lowerLimits()[k] * kDegPerRad, hand_->upperLimits()[k] * kDegPerRad);
    axisCommand("p", pos);
  });
}

DriverResult SdhHand::setPower(bool on) {
  if (!connected_) return {DriverStatus::NotConnected, describe() + ": not connected"};
  return guarded([&] {
    const auto got = axisCommand("power", std::vector<double>(sdh::kNumAxes, on ? 1.0 : 0.0));
    for (int k = 0; k < sdh::kNumAxes; ++k)
      if ((got[k] != 0.0) != on)
        throw Fault{DriverStatus::DeviceError,
                    "axis " + std::to_string(k) + " did not power " + (on ? "on" : "off")};
  });
}

}  // namespace tipgrasp::robot_io
